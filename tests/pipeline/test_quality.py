"""Warning scores on hand-made timelines with known answers."""

import numpy as np

from curveguard.pipeline.quality import false_onsets, warning_quality


def _curves(entries, exits, dangerous):
    return {
        "curve": np.arange(len(entries)),
        "entry_time": np.asarray(entries, float),
        "exit_time": np.asarray(exits, float),
        "dangerous": np.asarray(dangerous, bool),
    }


def test_scores_leads_false_onsets_and_safe_distance() -> None:
    t = np.arange(0.0, 100.0, 0.1)
    level = np.full(t.size, "safe", dtype=object)
    level[(t >= 25.0) & (t < 31.0)] = "danger"  # 5 s ahead of the curve entered at 30 s
    level[(t >= 56.0) & (t < 59.0)] = "danger"  # 1.5 s ahead of the one at 57.5 s: too late
    level[(t >= 80.0) & (t < 81.0)] = "danger"  # nowhere near a dangerous curve: false
    speed = np.full(t.size, 20.0)
    curves = _curves([30.0, 57.5, 70.0], [35.0, 60.0, 75.0], [True, True, False])
    q = warning_quality(t, level.astype(str), speed, curves)
    assert (q.dangerous, q.warned, q.warned_any, q.false_dangers, q.unscored) == (2, 1, 2, 1, 0)
    np.testing.assert_allclose(q.lead_times_s, [5.0, 1.5], atol=1e-6)
    np.testing.assert_allclose(false_onsets(t, level.astype(str), curves), [80.0], atol=1e-6)
    # safe distance: 100 s at 20 m/s less the windows [15, 35] and [42.5, 60] (37.5 s)
    np.testing.assert_allclose(q.safe_km, (100.0 - 37.5) * 20.0 / 1000.0, atol=0.01)
    np.testing.assert_allclose(q.false_per_100km, 100.0 / q.safe_km)
    # the safe curve at 70 s has the danger of 56–59 s (for the curve at 57.5 s) in its window
    assert (q.safe_approaches, q.safe_warned) == (1, 1)
    np.testing.assert_allclose(q.danger_share, 10.0 / 100.0, atol=0.002)


def test_safe_approaches_are_scored_like_dangerous_ones() -> None:
    t = np.arange(0.0, 120.0, 0.1)
    level = np.full(t.size, "safe", dtype=object)
    level[(t >= 20.0) & (t < 22.0)] = "danger"  # 8–10 s before the safe curve at 30 s: warned
    level[(t >= 88.0) & (t < 89.0)] = "danger"  # 1–2 s before the one at 90 s: too late to count
    curves = _curves([30.0, 60.0, 90.0], [33.0, 63.0, 93.0], [False, False, False])
    q = warning_quality(t, level.astype(str), np.full(t.size, 20.0), curves)
    assert (q.dangerous, q.safe_approaches, q.safe_warned) == (0, 3, 1)
    np.testing.assert_allclose(q.safe_warned_share, 1 / 3)


def test_approaches_at_the_edges_of_the_frames_are_not_scored() -> None:
    t = np.arange(10.0, 60.0, 0.1)
    level = np.full(t.size, "safe")
    curves = _curves([12.0, 40.0, 65.0], [14.0, 45.0, 70.0], [True, True, True])
    q = warning_quality(t, level, np.full(t.size, 15.0), curves)
    # entered 2 s after the first frame (no time to warn) and after the last frame: not scored
    assert (q.dangerous, q.warned, q.unscored) == (1, 0, 2)


def test_approaches_too_fast_by_their_entry_are_counted_apart() -> None:
    t = np.arange(0.0, 100.0, 0.1)
    level = np.full(t.size, "safe", dtype=object)
    level[(t >= 24.0) & (t < 26.0)] = "danger"  # 6 s before the curve at 30 s
    curves = _curves([30.0, 60.0, 80.0], [33.0, 63.0, 83.0], [True, True, True])
    # mendable by comfortable braking until 5 s and 1 s before their entries, and until 0.5 s
    # inside the third: the first two were too fast by their entry, the third not
    curves["comfort_return_s"] = np.array([5.0, 1.0, -0.5])
    q = warning_quality(t, level.astype(str), np.full(t.size, 20.0), curves)
    assert (q.dangerous, q.warned, q.too_fast, q.too_fast_warned) == (3, 1, 2, 1)
