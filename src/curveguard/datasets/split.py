"""Train/val/test splits of a learning dataset, drawn by sequence so that no road (or stretch of a
recording) is in two splits; shared by the simulated datasets (:mod:`curveguard.sim.dataset`) and
the rig converter (:mod:`curveguard.datasets.rig`)."""

from __future__ import annotations

import math

import numpy as np

from curveguard.errors import InputError

SPLITS = ("train", "val", "test")
"""The split names, in the order of a split's shares."""

PAPER_SPLIT = (0.75, 0.05, 0.20)
"""The paper's shares of the sequences in train, val and test (its 1.5 M / 100 k / 400 k images)."""


def check_split(shares: tuple[float, ...]) -> None:
    """Refuse (:class:`~curveguard.errors.InputError`) anything but three shares >= 0 summing to 1.

    >>> check_split(PAPER_SPLIT)
    >>> check_split((0.5, 0.5, 0.5))
    Traceback (most recent call last):
    ...
    curveguard.errors.InputError: the split must be three shares >= 0 summing to 1
    """
    if len(shares) != 3 or min(shares) < 0 or not math.isclose(sum(shares), 1.0, abs_tol=1e-6):
        raise InputError("the split must be three shares >= 0 summing to 1")


def assign_splits(n_sequences: int, shares: tuple[float, float, float], seed: int) -> list[str]:
    """``train``/``val``/``test`` per sequence: counts by largest remainder, order shuffled by seed;
    every split with a positive share gets a sequence where there are enough.

    >>> assign_splits(20, PAPER_SPLIT, 0).count("train"), assign_splits(20, PAPER_SPLIT, 0).count("test")
    (15, 4)
    """
    raw = np.asarray(shares) * n_sequences
    counts = np.floor(raw).astype(int)
    for k in np.argsort(-(raw - counts))[: n_sequences - counts.sum()]:
        counts[k] += 1
    for k in range(3):  # a split with a share should not end up empty when it can be fed
        if shares[k] > 0 and counts[k] == 0 and counts.max() > 1:
            counts[int(np.argmax(counts))] -= 1
            counts[k] += 1
    names = [SPLITS[0]] * counts[0] + [SPLITS[1]] * counts[1] + [SPLITS[2]] * counts[2]
    order = np.random.default_rng(seed).permutation(n_sequences)
    return [names[i] for i in order]
