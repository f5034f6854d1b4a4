"""How good the warnings are, against a simulated ride's ground truth (``curves.parquet``).

A dangerous approach (a curve that, as ridden, needed more grip than the vehicle has) is *warned* if
the shown level was danger at some moment between ``window_s`` and ``lead_s`` seconds before the
curve's entry; its lead time is entry time minus the first such moment. An approach is scored only
if the analysed frames cover its entry and began at least ``lead_s + settle_s`` before it (a curve
entered in the first seconds of a recording could not have been warned in time by anything). A
danger onset that is neither in a dangerous approach's window nor inside a dangerous curve (entry to
exit) is a *false* danger; false dangers are counted per 100 km ridden outside those windows and
curves.

The same window is scored for every *safe* approach (a curve the rider took within grip): the share
of safe approaches with danger shown in it is the warning's false-positive rate per approach. Where
curves follow each other closely (a stack of hairpins), the windows of safe and dangerous approaches
overlap, and a warned share of dangerous approaches no higher than that of safe ones says the
warnings do not tell the two apart.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class WarningQuality:
    dangerous: int
    """Dangerous approaches scored (see the module docstring)."""
    warned: int
    """Dangerous approaches with danger shown at least ``lead_s`` before entry."""
    warned_any: int
    """Dangerous approaches with danger shown at any time in the window before entry."""
    lead_times_s: tuple[float, ...]
    false_dangers: int
    safe_km: float
    unscored: int = 0
    """Dangerous approaches at the very start or beyond the end of the frames, not scored."""
    safe_approaches: int = 0
    """Safe approaches scored (as dangerous ones are)."""
    safe_warned: int = 0
    """Safe approaches with danger shown at least ``lead_s`` before entry (as ``warned``)."""
    danger_share: float = 0.0
    """Share of the frames shown as danger."""
    too_fast: int = 0
    """Scored dangerous approaches that were too fast by their entry: their comfortable point of no
    return (``comfort_return_s`` of the simulator's curves, where given) lies before the entry, so
    braking at the rider's comfortable rate from the entry on could no longer keep within grip. A
    warning ``lead_s`` ahead of such an entry leaves the rider ``lead_s`` − ``comfort_return_s`` to
    react and still brake comfortably. The other dangerous approaches were mendable at the entry:
    their danger came from how the curve was ridden (speed held into it, then hard braking), and
    a warning ahead of them forecasts the rider's conduct rather than reading it from his state."""
    too_fast_warned: int = 0
    """Of those, warned at least ``lead_s`` before entry."""

    @property
    def safe_warned_share(self) -> float:
        return self.safe_warned / self.safe_approaches if self.safe_approaches else float("nan")

    @property
    def warned_share(self) -> float:
        return self.warned / self.dangerous if self.dangerous else float("nan")

    @property
    def median_lead_s(self) -> float:
        return float(np.median(self.lead_times_s)) if self.lead_times_s else float("nan")

    @property
    def false_per_100km(self) -> float:
        return 100.0 * self.false_dangers / self.safe_km if self.safe_km > 0 else float("nan")


def read_curves(ride_dir: str | Path) -> dict[str, NDArray]:
    import pyarrow.parquet as pq

    table = pq.read_table(Path(ride_dir) / "curves.parquet")
    return {k: np.asarray(v) for k, v in table.to_pydict().items()}


def _dangerous(curves: dict[str, NDArray]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Entry and exit times of the dangerous approaches."""
    bad = curves["dangerous"].astype(bool) if curves["curve"].size else np.zeros(0, bool)
    if not bad.size:
        return np.zeros(0), np.zeros(0)
    return curves["entry_time"][bad], curves["exit_time"][bad]


def false_onsets(
    time_s: NDArray[np.float64], level: NDArray[np.str_], curves: dict[str, NDArray], window_s: float = 15.0
) -> NDArray[np.float64]:
    """Times at which danger was raised outside every dangerous approach's window and curve."""
    danger = level == "danger"
    onsets = time_s[1:][danger[1:] & ~danger[:-1]]
    if danger.size and danger[0]:
        onsets = np.r_[time_s[0], onsets]
    entries, exits = _dangerous(curves)
    return np.asarray([t for t in onsets if not ((t >= entries - window_s) & (t <= exits)).any()])


def warning_quality(
    time_s: NDArray[np.float64],
    level: NDArray[np.str_],
    speed_mps: NDArray[np.float64],
    curves: dict[str, NDArray],
    *,
    lead_s: float = 3.0,
    window_s: float = 15.0,
    settle_s: float = 2.0,
) -> WarningQuality:
    """Score one ride's shown levels (per frame) against its curve truth."""
    danger = level == "danger"
    entries, exits = _dangerous(curves)
    t_first = float(time_s[0]) if time_s.size else 0.0
    t_last = float(time_s[-1]) if time_s.size else 0.0

    def scorable(t_entry: NDArray[np.float64]) -> NDArray[np.bool_]:
        return (t_entry >= t_first + lead_s + settle_s) & (t_entry <= t_last)

    scored = scorable(entries)
    no_return = np.full(entries.size, np.nan)
    if "comfort_return_s" in curves and entries.size:
        no_return = curves["comfort_return_s"][curves["dangerous"].astype(bool)]
    warned, warned_any, leads, too_fast, too_fast_warned = 0, 0, [], 0, 0
    for entry, back in zip(entries[scored], no_return[scored], strict=True):
        inside = (time_s >= entry - window_s) & (time_s <= entry) & danger
        in_time = False
        if inside.any():
            warned_any += 1
            first = float(time_s[inside][0])
            in_time = bool(entry - first >= lead_s)
            warned += in_time
            leads.append(entry - first)
        if back > 0.0:
            too_fast += 1
            too_fast_warned += in_time
    safe_entries = np.zeros(0)
    if curves["curve"].size:
        safe_entries = curves["entry_time"][~curves["dangerous"].astype(bool)]
    safe_entries = safe_entries[scorable(safe_entries)]
    safe_warned = sum(
        bool(((time_s >= e - window_s) & (time_s <= e - lead_s) & danger).any()) for e in safe_entries
    )
    false = int(false_onsets(time_s, level, curves, window_s).size)
    dt = np.diff(time_s, append=time_s[-1] if time_s.size else 0.0)
    in_window = np.zeros(time_s.size, bool)
    for entry, leave in zip(entries, exits, strict=True):
        in_window |= (time_s >= entry - window_s) & (time_s <= leave)
    safe_km = float(np.nansum(speed_mps * dt * ~in_window)) / 1000.0
    return WarningQuality(
        int(scored.sum()), warned, warned_any, tuple(leads), false, safe_km, int((~scored).sum()),
        safe_approaches=int(safe_entries.size), safe_warned=safe_warned,
        danger_share=float(danger.mean()) if danger.size else 0.0, too_fast=too_fast,
        too_fast_warned=too_fast_warned,
    )  # fmt: skip
