"""Map matching of GPS traces to the road network: HMM (Newson & Krumm 2009) with Viterbi decoding,
batch and online (fixed lag), and the road profile along a matched trace."""

from curveguard.matching.along import profile_along_trace
from curveguard.matching.hmm import MatchParams, emission_log, transition_log
from curveguard.matching.matcher import MatchedFix, MatchResult, OnlineMatcher, match

__all__ = [
    "MatchParams",
    "MatchResult",
    "MatchedFix",
    "OnlineMatcher",
    "emission_log",
    "match",
    "profile_along_trace",
    "transition_log",
]
