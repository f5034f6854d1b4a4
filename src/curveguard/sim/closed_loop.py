"""The closed loop of DESIGN §8: a simulated ride ridden again by a rider who reacts to curveguard's
danger warnings, to tell whether the warning saves him.

The rider of the open-loop ride (``truth.parquet``) rides on as before until a danger onset; from
``reaction_s`` after it (if the danger is still shown) he brakes at ``decel_mps2`` (harder where his
own ride braked harder there, see below), his acceleration going linearly from its value to −D
within ``ramp_s`` (kept where already below −D) and eased, as he leans, to what the g-g ellipse
leaves beside his lateral acceleration — the braking of the measure's point of no return
(:func:`curveguard.pipeline.measure.brakes_within_grip`), so that a danger shown by t_PNR(D) − R
lets him keep the curve within grip. He brakes until the warning clears — danger is no longer
shown (``through_caution``: no warning at all, a danger fallen to caution still asking him to
slow) — or he is at the grip speed of the first curve within ``look_ahead_m`` that he is faster
than: √(a_y,max/max|κ_path|) over the curve, κ_path = ω/u the curvature of his own line through it
(a line that cuts a curve bends tighter than the road in places). Then he holds that speed until
that curve's exit — where his own ride was slower there, he rides his own speed, unless that curve
was one he meant to take too fast (``intended_too_fast``) and he is at its grip speed: then he does
not brake hard inside it as his too-fast self meant to, and while braking for it he brakes at D, not at that
self's late hard braking; through such a curve he keeps to speeds from which braking at D brings
him down to his own ride beyond it. Where the danger is still shown as he holds (it was for a
curve beyond), he slows in the same way for the next curve within reach he is too fast for. From
the held curve's exit he rides on as before, accelerating at ``recover_mps2`` until he is back at
his own speeds: he never speeds up into a curve he was warned about. He never changes speed at
once: where he is faster than his own ride he brakes down to it at D, or as hard as his own ride
braked there if harder.

The world is the open-loop ride's: the same line through the lane, n(s); the same road; the same
sensor errors at the same instants. Each GPS fix keeps its error against the truth at its time and
is put at the closed-loop rider's position; the speed, the accelerometer's forward specific force
(u̇ + g·grade) and the gyroscope's roll rate likewise. The lean follows the speed on the same line,
tan φ = tan φ_open(s)·(u/u_open(s))² (the steady-turn relation tan φ = u·ω/g with ω = u·κ_path),
and the yaw rate ω = ω_open(s)·u/u_open(s). Up to the first braking the inputs are the open-loop
ride's own, so the levels are the open loop's to that instant. The g-g usage of the ride as ridden
is DESIGN §3's (:func:`curveguard.sim.rider.grip_usage`).

The live path is the caller's :class:`~curveguard.pipeline.stream.RideStream` (its route matched
on the open-loop ride: the same road), fed frame by frame as the rider moves.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2, Vehicle
from curveguard.pipeline.measure import ellipse_braking_mps2, gg_usage, path_curvature
from curveguard.pipeline.stream import FrameResult, RideStream, SensorFeed

FloatArray = NDArray[np.float64]
MIN_SPEED_MPS = 3.0
"""The closed-loop rider never brakes below this speed (the simulated rider's own floor), m/s."""


@dataclass(frozen=True)
class ReactingRider:
    """How the closed-loop rider answers a danger warning."""

    reaction_s: float = 1.5
    """From the danger onset to the start of braking, s (0 … 5)."""
    decel_mps2: float = 2.0
    """The deceleration he brakes at, m/s² (0.5 … 8)."""
    ramp_s: float = 0.5
    """Time his acceleration takes to reach −D, s (0 … 2)."""
    recover_mps2: float = 1.5
    """His acceleration back up to his own speeds past the curve, m/s² (0.2 … 5)."""
    through_caution: bool = False
    """Brake on while caution is shown after the danger (False: stop once danger is not shown)."""
    look_ahead_m: float = 300.0
    """How far ahead a curve may be for him to brake for it, m (10 … 2000; the planner's horizon)."""

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("reaction_s", 0.0, 5.0), ("decel_mps2", 0.5, 8.0), ("ramp_s", 0.0, 2.0),
            ("recover_mps2", 0.2, 5.0), ("look_ahead_m", 10.0, 2000.0),
        ):  # fmt: skip
            value = getattr(self, name)
            if not lo <= value <= hi:
                raise InputError(f"ReactingRider.{name} must be within [{lo}, {hi}], not {value}")


@dataclass(frozen=True)
class Reaction:
    """One reaction to a danger onset: when it was shown, when braking started and ended (NaN:
    not started, the danger cleared first; still braking at the end of the ride), the curve he
    braked for (−1: none ahead was faster than its grip speed) and why he stopped (``cleared``,
    ``grip speed``, ``cleared first``, ``ride ended``)."""

    onset_s: float
    brake_s: float
    release_s: float
    curve: int
    why: str


@dataclass(frozen=True, eq=False)
class ClosedLoopRide:
    """The ride as the reacting rider rode it: the frames of the live path and, at every truth
    sample up to the end, time (s), arc length s (m), speed (m/s), acceleration u̇ (m/s²), road
    curvature (1/m), yaw rate (rad/s) and roll (rad)."""

    frames: tuple[FrameResult, ...]
    truth: dict[str, FloatArray]
    reactions: tuple[Reaction, ...]

    def curves_as_ridden(self, curves: Mapping[str, NDArray], vehicle: Vehicle) -> dict[str, NDArray]:
        """``curves`` (``curves.parquet``'s columns) with entry and exit times and the peak g-g
        usage of this ride (:func:`peak_usage`); a curve not left by the end of the ride gets a NaN
        exit time and usage (and a NaN entry time if not reached either)."""
        t, s = self.truth["time"], self.truth["s"]
        start, end = np.asarray(curves["start_s"], float), np.asarray(curves["end_s"], float)
        out = {key: np.asarray(v) for key, v in curves.items()}
        out["entry_time"] = np.where(start <= s[-1], np.interp(start, s, t), np.nan)
        out["exit_time"] = np.where(end <= s[-1], np.interp(end, s, t), np.nan)
        out["peak_grip"] = peak_usage(self.truth, curves, vehicle)
        return out


def peak_usage(truth: Mapping[str, NDArray], curves: Mapping[str, NDArray], vehicle: Vehicle) -> FloatArray:
    """Each curve's peak g-g usage (u̇/a_x,max)² + (u·ω/a_y,max)² over the ``truth`` samples
    (``s``, ``speed``, ``accel``, ``yaw_rate``) inside it; NaN for a curve not left by the last
    sample. The closed loop compares the open-loop ride's and its own on these same samples."""
    s = np.asarray(truth["s"], float)
    usage = gg_usage(
        truth["accel"], np.asarray(truth["speed"], float) * np.asarray(truth["yaw_rate"], float),
        vehicle.ax_max, vehicle.ay_max,
    )  # fmt: skip
    start, end = np.asarray(curves["start_s"], float), np.asarray(curves["end_s"], float)
    peak = np.full(start.size, np.nan)
    for k in np.nonzero(end <= s[-1])[0]:
        inside = (s >= start[k]) & (s <= end[k])
        peak[k] = float(usage[inside].max()) if inside.any() else 0.0
    return peak


@dataclass(eq=False)
class _Rider:
    """The reacting rider's state between truth samples (module docstring)."""

    style: ReactingRider
    curves: Mapping[str, NDArray]
    grip_mps: FloatArray
    """Each curve's grip speed on the rider's line, m/s."""
    col: Mapping[str, FloatArray]
    """The open-loop ride's truth (his own ride)."""
    vehicle: Vehicle
    mode: str = "own"
    """``own`` (his ride; back up at ``recover_mps2`` where slower), ``brake``, ``hold``."""
    shown: str = "unknown"
    onset: float = math.nan
    brake_start: tuple[float, float] = (math.nan, 0.0)
    """(time s, acceleration m/s² when braking started)."""
    target: int = -1
    hold_mps: float = math.inf
    reactions: list[Reaction] = field(default_factory=list)
    spell: float = math.nan
    """Onset of the danger shown now (NaN: none shown)."""
    settled: bool = False
    """Whether the hold began at the target curve's grip speed (else the warning cleared first)."""

    def see(self, t: float, level: str) -> None:
        if level == "danger" and self.shown != "danger":
            self.onset = self.spell = t
        if level != "danger":
            self.spell = math.nan
        self.shown = level

    def decide(self, t: float, s: float, u: float, a: float) -> bool:
        """Update the mode at (t, s, u, a); True when braking starts now."""
        st, curves = self.style, self.curves
        if self.mode == "brake":
            cleared = self.shown == "safe" if st.through_caution else self.shown != "danger"
            why = "cleared" if cleared else ""
            if self.target >= 0 and u <= float(self.grip_mps[self.target]):
                why = "grip speed"
            if why:
                self._end(t, why)
                self.mode, self.hold_mps = ("hold", u) if self.target >= 0 else ("own", math.inf)
                self.settled = why == "grip speed"
            return False
        if self.mode == "hold" and s > float(curves["end_s"][self.target]):
            self.mode, self.hold_mps = "own", math.inf
        if math.isfinite(self.onset) and t >= self.onset + st.reaction_s:
            onset, self.onset = self.onset, math.nan
            if self.shown != "danger":
                self.reactions.append(Reaction(onset, math.nan, math.nan, -1, "cleared first"))
                return False
            return self._brake_for(self._ahead(s, u), onset, t, a)
        if math.isfinite(self.spell) and not math.isfinite(self.onset):
            # the danger he reacted to is still shown past the curve he slowed for: he slows for
            # the next curve within reach that he is too fast for, if there is one
            ahead = self._ahead(s, u)
            if ahead >= 0 and ahead != self.target:
                return self._brake_for(ahead, self.spell, t, a)
        return False

    def _ahead(self, s: float, u: float) -> int:
        """The first curve within ``look_ahead_m`` not yet left whose grip speed he is above (−1:
        none)."""
        start, end = np.asarray(self.curves["start_s"], float), np.asarray(self.curves["end_s"], float)
        near = (end > s) & (start <= s + self.style.look_ahead_m) & (self.grip_mps < u)
        return int(np.nonzero(near)[0][0]) if near.any() else -1

    def _brake_for(self, target: int, onset: float, t: float, a: float) -> bool:
        self.target = target
        self.mode, self.brake_start = "brake", (t, a)
        self.reactions.append(Reaction(onset, t, math.nan, target, "ride ended"))
        return True

    def meant_too_fast(self) -> bool:
        """Whether the curve he brakes or holds his speed for was one his own ride meant to take too
        fast."""
        flags = self.curves.get("intended_too_fast")
        return bool(flags[self.target]) if flags is not None and self.target >= 0 else False

    def _end(self, t: float, why: str) -> None:
        r = self.reactions[-1]
        self.reactions[-1] = Reaction(r.onset_s, r.brake_s, t, r.curve, why)

    def accel(self, t: float, s: float, u: float, dt: float) -> float:
        """The braking command at ``t`` (only in ``brake``), m/s², eased to what the g-g ellipse
        leaves beside his lateral acceleration now and one step ahead."""
        t0, a0 = self.brake_start
        a_end = min(a0, -self.style.decel_mps2)
        ramp = 1.0 if self.style.ramp_s <= 0 else min((t - t0) / self.style.ramp_s, 1.0)
        kappa = max(_at(self.col, s, "kappa"), _at(self.col, s + u * dt, "kappa"))
        room = float(
            ellipse_braking_mps2(np.array([u]), np.array([kappa]), self.vehicle.ax_max, self.vehicle.ay_max)[
                0
            ]
        )
        return min(max(a0 + (a_end - a0) * ramp, -room), room)

    def own_reach_mps(self, s: float) -> float:
        """Past a curve he meant to take too fast, the fastest he may ride at s and still brake at D
        down to his own speeds beyond that curve: √min(u_own(x)² + 2·D·(x − s)) over x ≥ s past
        its exit, m/s (inf: none)."""
        c = self.col
        beyond = c["s"] > float(self.curves["end_s"][self.target])
        reach = c["speed"] ** 2 + 2.0 * self.style.decel_mps2 * (c["s"] - s)
        keep = beyond & (c["s"] >= s)
        return math.sqrt(max(float(reach[keep].min()), 0.0)) if keep.any() else math.inf


def ride_closed_loop(
    stream: RideStream,
    truth: Mapping[str, NDArray],
    curves: Mapping[str, NDArray],
    feed: SensorFeed,
    rider: ReactingRider = ReactingRider(),
    seconds: float = math.inf,
    frame_every: int = 3,
    camera_height_m: float = 1.1,
    vehicle: Vehicle = Vehicle(),
) -> ClosedLoopRide:
    """Ride the open-loop ride's ``truth`` (``truth.parquet``'s columns) again with ``rider``
    reacting to ``stream``'s levels, a frame every ``frame_every`` truth samples up to ``seconds``;
    ``feed`` holds the open-loop ride's sensors (their errors are kept), ``curves`` its curves
    (``curves.parquet``), ``camera_height_m`` the ride's camera height above the contact point
    (m, for the oracle lane offset), ``vehicle`` the vehicle (its g-g limits)."""
    tt = np.asarray(truth["time"], float)
    last = int(np.searchsorted(tt, seconds, side="right"))
    if last < 2:
        raise InputError("the closed loop needs at least two truth samples within the seconds asked")
    col = {k: np.asarray(v, float) for k, v in truth.items() if k not in ("frame",)}
    sens = _Sensors(feed, col)
    hist = {k: np.full(last, np.nan) for k in ("time", "s", "speed", "accel", "roll")}
    col["kappa"] = path_curvature(col)
    me = _Rider(rider, curves, line_grip_mps(col, curves, vehicle.ay_max), col, vehicle)
    deviated = math.inf
    frames: list[FrameResult] = []
    s, u, a = col["s"][0], col["speed"][0], col["accel"][0]
    for k in range(last):
        t = float(tt[k])
        if k and math.isfinite(deviated):
            s, u, a = _step(me, col, float(tt[k - 1]), t, s, u)
        elif k:
            s, u, a = col["s"][k], col["speed"][k], col["accel"][k]
        own_u = float(np.interp(s, col["s"], col["speed"]))
        roll = col["roll"][k] if not math.isfinite(deviated) else _lean(col, s, u, own_u)
        for key, value in (("time", t), ("s", s), ("speed", u), ("accel", a), ("roll", roll)):
            hist[key][k] = value
        if k % frame_every == 0:
            sens.fill(hist, k, deviated)
            sens.live.feed(stream, t)
            offset = col["offset_m"][k]
            if math.isfinite(deviated):
                offset = _at(col, s, "offset_m") + camera_height_m * (
                    math.sin(roll) - math.sin(_at(col, s, "roll"))
                )
            frames.append(stream.push_observation(t, float(offset), float(roll)))
            me.see(t, frames[-1].level)
        if me.decide(t, s, u, a) and not math.isfinite(deviated):
            deviated = t
    ratio = hist["speed"] / np.maximum(np.interp(hist["s"], col["s"], col["speed"]), 1e-6)
    ridden = {
        "time": hist["time"], "s": hist["s"], "speed": hist["speed"], "accel": hist["accel"],
        "curvature": np.interp(hist["s"], col["s"], col["curvature"]),
        "yaw_rate": np.interp(hist["s"], col["s"], col["yaw_rate"]) * ratio, "roll": hist["roll"],
    }  # fmt: skip
    return ClosedLoopRide(tuple(frames), ridden, tuple(me.reactions))


def line_grip_mps(
    truth: Mapping[str, NDArray], curves: Mapping[str, NDArray], ay_max_mps2: float
) -> FloatArray:
    """Each curve's grip speed on the line ridden through it, √(a_y,max/max|κ_path|) with
    κ_path = ω/u from the ride's ``truth`` (yaw rate, speed) inside the curve
    (:func:`~curveguard.pipeline.measure.path_curvature`), m/s."""
    s = np.asarray(truth["s"], float)
    kappa = path_curvature(truth)
    out = []
    for lo, hi in zip(np.asarray(curves["start_s"], float), np.asarray(curves["end_s"], float), strict=True):
        inside = (s >= lo) & (s <= hi)
        out.append(math.sqrt(ay_max_mps2 / max(float(kappa[inside].max()) if inside.any() else 0.0, 1e-6)))
    return np.asarray(out)


def _at(col: Mapping[str, FloatArray], s: float, key: str) -> float:
    return float(np.interp(s, col["s"], col[key]))


def _lean(col: Mapping[str, FloatArray], s: float, u: float, own_u: float) -> float:
    """The roll on the open-loop line at arc length s ridden at u: tan φ scales with u²."""
    return math.atan(math.tan(_at(col, s, "roll")) * (u / max(own_u, 1e-6)) ** 2)


def _step(
    me: _Rider, col: Mapping[str, FloatArray], t0: float, t1: float, s: float, u: float
) -> tuple[float, float, float]:
    """(s, u, u̇) at t1 from (s, u) at t0 under the rider's mode."""
    dt = t1 - t0
    ahead = s + u * dt
    own = float(np.interp(ahead, col["s"], col["speed"]))
    # where faster than his own ride he brakes down to it at D, or as hard as he braked there
    floor = u - max(me.style.decel_mps2, -float(np.interp(ahead, col["s"], col["accel"]))) * dt
    if me.mode == "brake":  # at D, or as his own ride slowed there, unless he meant to be too fast
        u1 = u + me.accel(0.5 * (t0 + t1), s, u, dt) * dt
        u1 = max(u1 if me.meant_too_fast() else max(min(own, u1), floor), min(MIN_SPEED_MPS, u))
    elif me.mode == "hold":
        if me.meant_too_fast() and me.settled:
            u1 = max(min(me.hold_mps, me.own_reach_mps(ahead)), floor)
        else:
            u1 = max(min(own, me.hold_mps), floor)
        me.hold_mps = min(me.hold_mps, u1)
    else:  # his own ride again, back up to it at his recovery acceleration
        u1 = max(min(own, u + me.style.recover_mps2 * dt), floor)
    return s + 0.5 * (u + u1) * dt, u1, (u1 - u) / dt


@dataclass(eq=False)
class _Sensors:
    """The open-loop sensors, and their errors against the open-loop truth at their instants, put
    at the closed-loop rider's state for every instant after he left the open-loop ride."""

    feed: SensorFeed
    col: Mapping[str, FloatArray]
    live: SensorFeed = field(init=False)
    _done: list[int] = field(default_factory=lambda: [0, 0, 0])

    def __post_init__(self) -> None:
        f, c, t = self.feed, self.col, self.col["time"]
        self.live = SensorFeed(
            f.fix_time_s, f.lat.copy(), f.lon.copy(), f.speed_mps.copy(), f.accel_time_s,
            f.accel_mps2.copy(), f.accel_count, f.gyro_time_s, f.roll_rate_rps.copy(),
        )  # fmt: skip
        self.err_lat = f.lat - np.interp(f.fix_time_s, t, c["lat"])
        self.err_lon = f.lon - np.interp(f.fix_time_s, t, c["lon"])
        self.err_speed = f.speed_mps - np.interp(f.fix_time_s, t, c["speed"])
        force = c["accel"] + GRAVITY_MPS2 * c["grade"]
        self.err_accel = f.accel_mps2 - np.interp(f.accel_time_s, t, force)
        self.err_gyro = f.roll_rate_rps - np.interp(f.gyro_time_s, t, np.gradient(c["roll"], t))

    def fill(self, hist: Mapping[str, FloatArray], k: int, deviated: float) -> None:
        """Write the values of every sensor instant after ``deviated`` up to sample ``k``."""
        ht = hist["time"][: k + 1]
        if not math.isfinite(deviated) or ht.size < 2:
            return
        c, live = self.col, self.live

        def now(times: NDArray, which: int) -> NDArray[np.intp]:
            idx = np.arange(self._done[which], int(np.searchsorted(times, ht[-1], side="right")))
            self._done[which] = max(self._done[which], int(idx[-1]) + 1 if idx.size else 0)
            return idx[times[idx] > deviated]

        def at(times: NDArray, key: str) -> NDArray:
            return np.interp(times, ht, hist[key][: k + 1])

        i = now(live.fix_time_s, 0)
        s = at(live.fix_time_s[i], "s")
        live.lat[i] = np.interp(s, c["s"], c["lat"]) + self.err_lat[i]
        live.lon[i] = np.interp(s, c["s"], c["lon"]) + self.err_lon[i]
        live.speed_mps[i] = np.maximum(at(live.fix_time_s[i], "speed") + self.err_speed[i], 0.0)
        i = now(live.accel_time_s, 1)
        grade = np.interp(at(live.accel_time_s[i], "s"), c["s"], c["grade"])
        live.accel_mps2[i] = at(live.accel_time_s[i], "accel") + GRAVITY_MPS2 * grade + self.err_accel[i]
        i = now(live.gyro_time_s, 2)
        rate = np.gradient(hist["roll"][: k + 1], ht)
        live.roll_rate_rps[i] = np.interp(live.gyro_time_s[i], ht, rate) + self.err_gyro[i]
