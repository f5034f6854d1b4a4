"""Map matching of GPS traces to the road network: HMM (Newson & Krumm 2009) with Viterbi decoding,
batch and online (fixed lag), and the road profile along a matched trace; imported on first use."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.matching.along import profile_along_trace as profile_along_trace
    from curveguard.matching.hmm import MatchParams as MatchParams
    from curveguard.matching.hmm import emission_log as emission_log
    from curveguard.matching.hmm import transition_log as transition_log
    from curveguard.matching.matcher import MatchedFix as MatchedFix
    from curveguard.matching.matcher import MatchResult as MatchResult
    from curveguard.matching.matcher import OnlineMatcher as OnlineMatcher
    from curveguard.matching.matcher import match as match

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
