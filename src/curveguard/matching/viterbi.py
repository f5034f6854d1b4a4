"""Viterbi decoding in log space over a chain of fixes with a variable number of states, breaking
the chain (and starting a new one) where a fix has no candidate, where the caller forbids a
transition (a time gap), or where no state of the next fix can be reached from any of this one —
Newson and Krumm's "breaks" (2009, §4.4), instead of failing the whole trace.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def decode(
    start: NDArray[np.int64], emission: NDArray[np.float64], transitions: list[NDArray[np.float64] | None]
) -> tuple[NDArray[np.int64], list[tuple[int, int]]]:
    """The most probable state of each fix, as an index into the flat state arrays (−1 where a fix
    has no state), and the chains (first fix, last fix) decoded independently.

    ``start[i]:start[i+1]`` are fix i's states, ``emission`` their log-probabilities, and
    ``transitions[i]`` the (n_i, n_{i+1}) log-probabilities from fix i to fix i+1 (``None``: break).

    >>> s = np.array([0, 2, 4]); e = np.log([0.6, 0.4, 0.5, 0.5])
    >>> t = [np.log(np.array([[0.1, 0.9], [0.9, 0.1]]))]
    >>> decode(s, e, t)[0].tolist()
    [0, 3]
    """
    n = start.size - 1
    best = np.full(n, -1, dtype=np.int64)
    chains: list[tuple[int, int]] = []
    back: list[NDArray[np.int64] | None] = [None] * n
    score: NDArray[np.float64] | None = None
    first = -1

    def finish(last: int) -> None:
        if score is None or first < 0:
            return
        j = int(np.argmax(score))
        for i in range(last, first - 1, -1):
            best[i] = start[i] + j
            b = back[i]
            if b is not None:
                j = int(b[j])
        chains.append((first, last))

    for i in range(n):
        e = emission[start[i] : start[i + 1]]
        if e.size == 0:
            finish(i - 1)
            score, first = None, -1
            continue
        trans = transitions[i - 1] if i > 0 and score is not None else None
        if trans is None:
            finish(i - 1)
            score, first = e.copy(), i
            continue
        assert score is not None  # a transition exists only after a first fix
        total = score[:, None] + trans
        arg = np.argmax(total, axis=0)
        val = total[arg, np.arange(total.shape[1])]
        if not np.isfinite(val).any():
            finish(i - 1)
            score, first = e.copy(), i
            continue
        back[i] = arg
        score = val + e
    finish(n - 1)
    return best, chains
