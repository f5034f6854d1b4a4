"""The warning measure of DESIGN §8: does the warning come while the rider can still mend the
approach with ordinary braking, and how often does it cry wolf? Computed from a simulated ride's
truth (``truth.parquet``: time, s, speed, accel, curvature per sample; ``curves.parquet``: each
curve's stations, entry and exit times and peak g-g usage as ridden) and the shown levels.

Definitions (times in s on the ride's clock, D a deceleration in m/s²):

- An approach is the span from ``APPROACH_S`` (20 s) before a curve's entry to its exit. It is
  **dangerous** when its peak g-g usage as ridden exceeds 1, **clearly safe** below 0.8, **grey**
  between (counted neither way).
- **t_PNR(D)**, the point of no return for braking at D: the truth sample before the first one, from
  entry − 20 s on, from which braking no longer keeps the curve within grip. Braking from t: the
  acceleration goes linearly from its value at t to −D within ``RAMP_S`` (0.5 s; kept where already
  below −D), then stays −D, but never beyond what the g-g ellipse leaves beside the lateral
  acceleration (the rider eases the brake as he leans, :func:`ellipse_braking_mps2`); the curve is
  kept within grip when u²κ ≤ a_y,max at every step inside it, κ the curvature of the line ridden
  (|ω|/u from the truth), so that the g-g usage stays ≤ 1 there — the test of "dangerous" itself.
  Integrated in steps of ``STEP_S`` (1/30 s, the truth's). Only samples before the ride itself
  first goes beyond grip inside the curve are candidates (from then on nothing he does mends it);
  where braking from every one of them holds (the danger lay in how the curve was ridden — braking
  or accelerating hard in it — not in the approach speed), t_PNR is that first instant beyond grip;
  −inf where braking fails from the first sample of the approach on.
- **Warnable**: t_PNR(2) − 1.5 s lies at least 5 s after the frames begin.
- **In time**: danger shown at some frame in [entry − 20 s, t_PNR(2) − 1.5 s]; its **lead** is
  t_PNR(2) − the first danger frame of the approach. **Floor**: danger shown before
  t_PNR(4) − 1.0 s. **Late**: danger first shown after t_PNR(2) − 1.5 s, by the exit. **Missed**:
  no danger shown from entry − 20 s to the exit.
- **The grid**: in time for a rider who brakes at D after a reaction R, the first danger by
  t_PNR(D) − R, for D ∈ :data:`GRID_DECEL_MPS2` × R ∈ :data:`GRID_REACTION_S`, over the same
  warnable approaches.
- **Closed loop** (:func:`closed_loop_summary`): each ride ridden again by a rider who reacts to the
  danger warning (``curveguard.sim.closed_loop``); the share of the dangerous approaches made safe
  (peak usage ≤ 1 as ridden then) and the clearly safe approaches made dangerous (above 1).
- **Nuisance**: danger onsets outside every dangerous and grey approach, per 100 km and per hour of
  the riding outside them. **Safe approaches warned**: clearly safe approaches with a danger onset
  in them. **Precision**: the share of danger onsets inside a dangerous approach.

Shares come with their Wilson 95 % interval (:func:`wilson_interval`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from curveguard.params import Vehicle

APPROACH_S = 20.0
RAMP_S = 0.5
REACTION_S = 1.5
FLOOR_MARGIN_S = 1.0
SETTLE_S = 5.0
DANGER_USAGE, SAFE_USAGE = 1.0, 0.8
GRID_DECEL_MPS2 = (1.5, 2.0, 3.5)
GRID_REACTION_S = (1.0, 1.5, 2.5)
STEP_S = 1.0 / 30.0
STOPPED_MPS = 0.1


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a share k/n (95 % for z = 1.96); (nan, nan) for n = 0.

    >>> [round(x, 3) for x in wilson_interval(4, 10)]
    [0.168, 0.687]
    >>> wilson_interval(0, 0)
    (nan, nan)
    """
    if n <= 0:
        return (math.nan, math.nan)
    if not 0 <= k <= n:
        raise ValueError(f"a share needs 0 <= k <= n, not {k} of {n}")
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(centre - half, 0.0), min(centre + half, 1.0))


def braked_speed(
    s0_m: float, u0_mps: float, a0_mps2: float, decel_mps2: float, stations_m: NDArray
) -> NDArray[np.float64]:
    """Speed (m/s) at ``stations_m`` (≥ s0) of a rider who brakes from (s0, u0, a0): his
    acceleration goes linearly to −D within :data:`RAMP_S` (kept where already below −D), then
    stays −D, u(s)² = u1² − 2·D·(s − s1) after the ramp; never below 0.

    Steady at 20 m/s, braking at 2 m/s²: after the ramp (0.5 s, 9.92 m, 19.5 m/s) the speed falls as
    √(19.5² − 4·(s − 9.92)):

    >>> [round(float(v), 2) for v in braked_speed(0.0, 20.0, 0.0, 2.0, np.array([0.0, 9.92, 50.0]))]
    [20.0, 19.5, 14.83]
    """
    a_end = min(a0_mps2, -decel_mps2)
    tau = np.linspace(0.0, RAMP_S, 51)
    u = u0_mps + a0_mps2 * tau + 0.5 * (a_end - a0_mps2) * tau**2 / RAMP_S
    s = s0_m + u0_mps * tau + 0.5 * a0_mps2 * tau**2 + (a_end - a0_mps2) * tau**3 / (6 * RAMP_S)
    stop = np.nonzero(u <= 0.0)[0]
    if stop.size:  # stopped within the ramp
        k = int(stop[0])
        return np.where(stations_m <= s[k], np.interp(stations_m, s[: k + 1], np.maximum(u[: k + 1], 0)), 0.0)
    after = np.sqrt(np.maximum(u[-1] ** 2 + 2.0 * a_end * (stations_m - s[-1]), 0.0))
    return np.where(stations_m <= s[-1], np.interp(stations_m, s, u), after)


def gg_usage(accel_mps2: NDArray, lateral_mps2: NDArray, ax_max_mps2: float, ay_max_mps2: float) -> NDArray:
    """The g-g usage of DESIGN §3's ellipse, (u̇/a_x,max)² + (a_lat/a_y,max)² (above 1: beyond grip).

    >>> round(float(gg_usage(np.array(2.0), np.array(7.0), 4.0, 7.0)), 2)
    1.25
    """
    return (np.asarray(accel_mps2, float) / ax_max_mps2) ** 2 + (
        np.asarray(lateral_mps2, float) / ay_max_mps2
    ) ** 2


def ellipse_braking_mps2(
    speed_mps: NDArray, curvature_1pm: NDArray, ax_max_mps2: float, ay_max_mps2: float
) -> NDArray:
    """The most longitudinal acceleration, in either sense (m/s², ≥ 0), that the g-g ellipse of
    DESIGN §3 leaves at speed u on a path of curvature κ: a_x,max·√(1 − (u²κ/a_y,max)²), 0 where the
    lateral acceleration alone uses it all.

    >>> [round(float(a), 2) for a in ellipse_braking_mps2(np.array([20.0, 20.0, 20.0]),
    ...                                                    np.array([0.0, 0.014, 0.02]), 4.0, 7.0)]
    [4.0, 2.4, 0.0]
    """
    lateral = np.asarray(speed_mps, float) ** 2 * np.abs(np.asarray(curvature_1pm, float)) / ay_max_mps2
    return ax_max_mps2 * np.sqrt(np.maximum(1.0 - lateral**2, 0.0))


def path_curvature(truth: Mapping[str, NDArray]) -> NDArray[np.float64]:
    """|κ| of the line ridden, 1/m: |ω|/u from the truth's yaw rate where it has one (the line, which
    bends tighter than the road where it cuts a curve), else the road's |κ|."""
    if "yaw_rate" in truth:
        return np.abs(np.asarray(truth["yaw_rate"], float)) / np.maximum(
            np.asarray(truth["speed"], float), 1.0
        )
    return np.abs(np.asarray(truth["curvature"], float))


def brakes_within_grip(
    s0_m: NDArray, u0_mps: NDArray, a0_mps2: NDArray, decel_mps2: float, stations_m: NDArray,
    curvature_1pm: NDArray, start_m: float, end_m: float, ax_max_mps2: float, ay_max_mps2: float,
    dt_s: float = STEP_S,
) -> NDArray[np.bool_]:  # fmt: skip
    """For riders at (s0, u0, a0) who brake from now on, whether each keeps the curve [start, end]
    within grip: his acceleration goes linearly from a0 to −D within :data:`RAMP_S` (kept where
    already below −D), then −D, and never beyond the ellipse (|a| ≤
    :func:`ellipse_braking_mps2`: he eases the brake as he leans); within grip when his lateral
    acceleration u²κ stays within a_y,max at every step inside the curve (so the ellipse holds
    there). ``curvature_1pm`` is the path's |κ| at ``stations_m``; steps of ``dt_s`` (u₁ = u + a·dt,
    s₁ = s + (u + u₁)·dt/2, the closed-loop rider's own), until past ``end_m`` or stopped."""
    s, u = np.array(s0_m, float), np.array(u0_mps, float)
    a0 = np.asarray(a0_mps2, float)
    a_end = np.minimum(a0, -decel_mps2)
    ok = np.ones(s.size, bool)
    active = s <= end_m
    tau = 0.0
    while active.any():
        kappa = np.interp(s, stations_m, curvature_1pm)
        bad = active & (s >= start_m) & (u * u * kappa > ay_max_mps2 * (1 + 1e-9))
        ok &= ~bad
        active &= ~bad
        ramp = 1.0 if RAMP_S <= 0 else min((tau + 0.5 * dt_s) / RAMP_S, 1.0)
        cap = ellipse_braking_mps2(u, kappa, ax_max_mps2, ay_max_mps2)
        a = np.clip(a0 + (a_end - a0) * ramp, -cap, cap)
        u1 = np.maximum(u + a * dt_s, 0.0)
        s = np.where(active, s + 0.5 * (u + u1) * dt_s, s)
        u = np.where(active, u1, u)
        active &= (s <= end_m) & (u > STOPPED_MPS)
        tau += dt_s
    return ok


def no_return_time(
    truth: Mapping[str, NDArray], start_m: float, end_m: float, entry_s: float, exit_s: float,
    decel_mps2: float, ay_max_mps2: float, ax_max_mps2: float = Vehicle().ax_max,
) -> float:  # fmt: skip
    """t_PNR(D) of one curve (module docstring), from the truth samples (``time``, ``s``, ``speed``,
    ``accel``, and ``yaw_rate`` or ``curvature``, :func:`path_curvature`): the latest sample before
    the first one, from entry − 20 s on, whose braking (:func:`brakes_within_grip`) fails, and
    before the ride first goes beyond grip in the curve."""
    t, s = np.asarray(truth["time"], float), np.asarray(truth["s"], float)
    if not ((s >= start_m) & (s <= end_m)).any():
        return math.nan
    kappa = path_curvature(truth)
    speed, accel = np.asarray(truth["speed"], float), np.asarray(truth["accel"], float)
    usage = gg_usage(accel, speed**2 * kappa, ax_max_mps2, ay_max_mps2)
    over = np.nonzero((s >= start_m) & (s <= end_m) & (t <= exit_s) & (usage > 1.0))[0]
    last_s = float(t[over[0]]) if over.size else float(exit_s)  # beyond grip from then on, whatever he does
    idx = np.nonzero((t >= entry_s - APPROACH_S) & (t < last_s) & (s <= end_m))[0]
    if idx.size == 0:
        return last_s

    held = brakes_within_grip(
        s[idx], speed[idx], accel[idx], decel_mps2, s, kappa, start_m, end_m, ax_max_mps2, ay_max_mps2
    )
    bad = np.nonzero(~held)[0]
    if bad.size == 0:
        return last_s
    return -math.inf if bad[0] == 0 else float(t[idx[bad[0] - 1]])


def onsets(time_s: NDArray, levels: NDArray, level: str = "danger") -> NDArray[np.float64]:
    """Times at which the shown level becomes ``level`` (from any other)."""
    on = np.asarray(levels) == level
    rise = on & ~np.concatenate([[False], on[:-1]])
    return np.asarray(time_s)[rise]


@dataclass(frozen=True)
class ApproachScore:
    """One dangerous approach scored."""

    curve: int
    entry_s: float
    t_pnr2_s: float
    t_pnr4_s: float
    warnable: bool
    first_danger_s: float
    """First danger frame from entry − 20 s to the exit (NaN: none)."""
    t_pnr_grid: tuple[tuple[float, float], ...] = ()
    """(D m/s², t_PNR(D) s) for each D of :data:`GRID_DECEL_MPS2`."""

    def in_time_for(self, decel_mps2: float, reaction_s: float) -> bool:
        """Danger first shown by t_PNR(D) − R (D one of the grid's)."""
        t_pnr = dict(self.t_pnr_grid)[decel_mps2]
        return self.first_danger_s <= t_pnr - reaction_s

    @property
    def in_time(self) -> bool:
        return self.first_danger_s <= self.t_pnr2_s - REACTION_S

    @property
    def floor(self) -> bool:
        return self.first_danger_s < self.t_pnr4_s - FLOOR_MARGIN_S

    @property
    def missed(self) -> bool:
        return math.isnan(self.first_danger_s)

    @property
    def lead_s(self) -> float:
        return self.t_pnr2_s - self.first_danger_s


@dataclass(frozen=True)
class RideMeasure:
    """The measure of one ride; add rides with :func:`combine`."""

    approaches: tuple[ApproachScore, ...]
    safe_approaches: int
    safe_warned: int
    grey: int
    nuisance: int
    onsets: int
    onsets_in_danger: int
    caution_onsets: int
    clear_km: float
    """Riding outside every dangerous and grey approach, km."""
    clear_h: float
    warned_3s: int = 0
    """Warnable dangerous approaches with danger shown ≥ 3 s before entry (the earlier measure)."""
    unscored: tuple[int, ...] = field(default=())
    """Dangerous approaches whose point of no return comes too early to be warnable."""


def measure_ride(
    time_s: NDArray, levels: NDArray, truth: dict[str, NDArray], curves: dict[str, NDArray],
    ay_max_mps2: float, ax_max_mps2: float = Vehicle().ax_max,
) -> RideMeasure:  # fmt: skip
    """The measure of one ride's shown ``levels`` at frame times ``time_s`` (module docstring), for a
    vehicle of limits ``ax_max_mps2`` and ``ay_max_mps2``."""
    time_s, levels = np.asarray(time_s, float), np.asarray(levels)
    t0, t_end = float(time_s[0]), float(time_s[-1])
    danger = levels == "danger"
    on = onsets(time_s, levels)
    usage = np.asarray(curves["peak_grip"], float)
    entries, exits = np.asarray(curves["entry_time"], float), np.asarray(curves["exit_time"], float)
    covered = exits <= t_end
    scored: list[ApproachScore] = []
    unwarnable: list[ApproachScore] = []
    warned_3s = 0
    for k in np.nonzero(covered & (usage > DANGER_USAGE))[0]:
        args = (float(curves["start_s"][k]), float(curves["end_s"][k]), float(entries[k]), float(exits[k]))
        t2 = no_return_time(truth, *args, 2.0, ay_max_mps2, ax_max_mps2)
        t4 = no_return_time(truth, *args, 4.0, ay_max_mps2, ax_max_mps2)
        window = (time_s >= entries[k] - APPROACH_S) & (time_s <= exits[k]) & danger
        first = float(time_s[window][0]) if window.any() else math.nan
        grid = tuple(
            (d, t2 if d == 2.0 else no_return_time(truth, *args, d, ay_max_mps2, ax_max_mps2))
            for d in GRID_DECEL_MPS2
        )
        score = ApproachScore(
            int(curves["curve"][k]), float(entries[k]), t2, t4, t2 - REACTION_S >= t0 + SETTLE_S, first,
            grid,
        )  # fmt: skip
        (scored if score.warnable else unwarnable).append(score)
        warned_3s += score.warnable and bool(((time_s <= entries[k] - 3.0) & window).any())
    # every dangerous and grey approach is kept out of the nuisance, those beyond the frames too
    spans = [(entries[k] - APPROACH_S, exits[k]) for k in np.nonzero(usage >= SAFE_USAGE)[0]]
    dangerous_spans = [(entries[k] - APPROACH_S, exits[k]) for k in np.nonzero(usage > DANGER_USAGE)[0]]
    outside = ~_within(on, spans)
    safe = np.nonzero(covered & (usage < SAFE_USAGE))[0]
    safe_warned = sum(bool(((on >= entries[k] - APPROACH_S) & (on <= exits[k])).any()) for k in safe)
    tt = np.asarray(truth["time"], float)
    keep = (tt >= t0) & (tt <= t_end)
    step = np.diff(np.asarray(truth["s"], float)[keep], prepend=np.nan)
    dt = np.diff(tt[keep], prepend=np.nan)
    clear = ~_within(tt[keep], spans)
    return RideMeasure(
        approaches=tuple(scored), safe_approaches=int(safe.size), safe_warned=int(safe_warned),
        grey=int((covered & (usage >= SAFE_USAGE) & (usage <= DANGER_USAGE)).sum()),
        nuisance=int(outside.sum()), onsets=int(on.size),
        onsets_in_danger=int(_within(on, dangerous_spans).sum()),
        caution_onsets=int(onsets(time_s, levels, "caution").size),
        clear_km=float(np.nansum(step[clear])) / 1000.0, clear_h=float(np.nansum(dt[clear])) / 3600.0,
        warned_3s=warned_3s, unscored=tuple(a.curve for a in unwarnable),
    )  # fmt: skip


def _within(times: NDArray, spans: list[tuple[float, float]]) -> NDArray[np.bool_]:
    out = np.zeros(np.asarray(times).size, bool)
    for lo, hi in spans:
        out |= (times >= lo) & (times <= hi)
    return out


def summarise(rides: list[RideMeasure]) -> dict[str, float | int | list[float] | None]:
    """The figures of DESIGN §8 over rides: counts, shares with Wilson 95 % intervals, rates, and
    the lead time t_PNR(2) − first danger (p5, median, p95) of the approaches warned."""
    app = [a for r in rides for a in r.approaches]
    n = len(app)
    out: dict[str, float | int | list[float] | None] = {"warnable_dangerous": n}
    out["unwarnable_dangerous"] = sum(len(r.unscored) for r in rides)
    for name, k in (
        ("in_time", sum(a.in_time for a in app)), ("floor", sum(a.floor for a in app)),
        ("late", sum(not a.in_time and not a.missed for a in app)), ("missed", sum(a.missed for a in app)),
        ("warned_3s_before_entry", sum(r.warned_3s for r in rides)),
    ):  # fmt: skip
        out[name] = k
        out[f"{name}_share"] = k / n if n else None
        out[f"{name}_ci95"] = list(wilson_interval(k, n)) if n else None
    safe, safe_warned = sum(r.safe_approaches for r in rides), sum(r.safe_warned for r in rides)
    km, hours = sum(r.clear_km for r in rides), sum(r.clear_h for r in rides)
    nuisance, total = sum(r.nuisance for r in rides), sum(r.onsets for r in rides)
    in_danger = sum(r.onsets_in_danger for r in rides)
    leads = np.array([a.lead_s for a in app if not a.missed])
    out.update({
        "clearly_safe_approaches": safe, "safe_warned": safe_warned,
        "safe_warned_share": safe_warned / safe if safe else None,
        "safe_warned_ci95": list(wilson_interval(safe_warned, safe)) if safe else None,
        "grey_approaches": sum(r.grey for r in rides), "clear_km": km, "clear_h": hours,
        "nuisance": nuisance, "nuisance_per_100km": 100 * nuisance / km if km else None,
        "nuisance_per_h": nuisance / hours if hours else None,
        "danger_onsets": total, "danger_precision": in_danger / total if total else None,
        "caution_per_100km": 100 * sum(r.caution_onsets for r in rides) / km if km else None,
        "lead_s_p5_median_p95": [float(x) for x in np.percentile(leads, [5, 50, 95])] if leads.size else None,
    })  # fmt: skip
    grid: dict[str, object] = {}
    for d in GRID_DECEL_MPS2:
        for r in GRID_REACTION_S:
            k = sum(a.in_time_for(d, r) for a in app)
            share, ci = (k / n, list(wilson_interval(k, n))) if n else (None, None)
            grid[f"D={d:g},R={r:g}"] = {"in_time": k, "share": share, "ci95": ci}
    out["in_time_grid"] = grid  # type: ignore[assignment]
    return out


def closed_loop_summary(
    rides: list[tuple[NDArray, NDArray]],
) -> dict[str, float | int | list[float] | None]:
    """The closed loop over rides, each a pair (peak g-g usage per curve as first ridden, the same
    curves' peak as ridden by the reacting rider; NaN: a curve he did not leave by the end): the
    dangerous approaches made safe and the clearly safe ones made dangerous, with Wilson 95 %
    intervals, over the curves the reacting rider left by the end (the first ride, faster, left
    them all).

    >>> open_, closed = np.array([1.2, 1.1, 0.5, 0.7, 1.3]), np.array([0.9, 1.05, 1.2, 0.6, np.nan])
    >>> out = closed_loop_summary([(open_, closed)])
    >>> out["dangerous"], out["made_safe"], out["clearly_safe"], out["made_dangerous"]
    (2, 1, 2, 1)
    """
    pairs = [(np.asarray(o, float), np.asarray(c, float)) for o, c in rides]
    both = [(o[np.isfinite(c)], c[np.isfinite(c)]) for o, c in pairs]
    dangerous = sum(int((o > DANGER_USAGE).sum()) for o, _ in both)
    made_safe = sum(int(((o > DANGER_USAGE) & (c <= DANGER_USAGE)).sum()) for o, c in both)
    safe = sum(int((o < SAFE_USAGE).sum()) for o, _ in both)
    made_dangerous = sum(int(((o < SAFE_USAGE) & (c > DANGER_USAGE)).sum()) for o, c in both)
    return {
        "dangerous": dangerous, "made_safe": made_safe,
        "made_safe_share": made_safe / dangerous if dangerous else None,
        "made_safe_ci95": list(wilson_interval(made_safe, dangerous)) if dangerous else None,
        "clearly_safe": safe, "made_dangerous": made_dangerous,
        "made_dangerous_share": made_dangerous / safe if safe else None,
        "made_dangerous_ci95": list(wilson_interval(made_dangerous, safe)) if safe else None,
        "not_left": sum(int((~np.isfinite(c)).sum()) for _, c in pairs),
    }  # fmt: skip


def read_truth(ride_dir: str | Path) -> dict[str, NDArray]:
    """The columns of a simulated ride's ``truth.parquet`` that the measure reads (``yaw_rate``
    where the file has it)."""
    import pyarrow.parquet as pq

    path = Path(ride_dir) / "truth.parquet"
    columns = ["time", "s", "speed", "accel", "curvature"]
    columns += ["yaw_rate"] if "yaw_rate" in pq.read_schema(path).names else []
    table = pq.read_table(path, columns=columns)
    return {k: np.asarray(v, float) for k, v in table.to_pydict().items()}
