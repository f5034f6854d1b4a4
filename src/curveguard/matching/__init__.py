"""Map matching of GPS traces to the road network: HMM (Newson & Krumm 2009) with Viterbi decoding,
batch and online (fixed lag), and the road profile along a matched trace; imported on first use."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "profile_along_trace": "along",
    "MatchParams": "hmm",
    "emission_log": "hmm",
    "transition_log": "hmm",
    "MatchedFix": "matcher",
    "MatchResult": "matcher",
    "OnlineMatcher": "matcher",
    "match": "matcher",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
