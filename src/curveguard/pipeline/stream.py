"""The live path: one GPS fix and one frame at a time in, the current warning out.

:class:`RideStream` holds the route's road profile, the estimators, the built-once warm-started
planner and the warning state. ``push_fix`` (and, with an accelerometer, ``push_accel``) feeds the
along-track filter; ``push_frame`` (or ``push_observation``, with LNet/RNet already run on a batch)
estimates the rider state at the frame's time (DESIGN §2: n(0) = b_r/2 + offset − h_c·sin φ),
plans the road ahead and returns a :class:`FrameResult`. Every step is causal: nothing after the
frame's time is used, so offline analysis (``analyze``, through :class:`SensorFeed`) goes through
exactly this path — with one option of its own: where the road ahead cannot ask the plan to brake,
the frame is safe without a plan (:mod:`curveguard.warning.screen`, :attr:`StreamOptions.screen`),
and the next plan starts cold.

The along-track filter runs on the reference line's arc length (the lane divider, DESIGN §2): the
receiver's speed over the ground is turned into that line's rate ṡ = u/(1 − nκ) before it is fused,
and the filter's rate back into the bike's speed for planning.

The yaw rate is taken as the steady-turn value g·tan φ / u of the estimated roll, which keeps the
start state consistent with the model's roll dynamics (a noisy independent yaw rate would start the
plan far from balance and ask for violent corrections that are not the rider's). The roll rate is a
gyroscope's where the ride has one (``push_roll_rate``), else the rate of the filtered roll.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from curveguard._filters import LowPass
from curveguard.errors import InputError, SolverError, StartStateError
from curveguard.params import GRAVITY_MPS2, Camera, CostWeights, Vehicle
from curveguard.perception.protocol import FramePerception
from curveguard.pipeline.estimate import AlongTrackFilter, EstimatorOptions, RouteProjector
from curveguard.pipeline.lean import TrackLean
from curveguard.planning import Planner, PlannerOptions, PlanProblem, PlanSolution, RiderState
from curveguard.planning.ocp import check_start_state
from curveguard.planning.status import SolveStatus
from curveguard.road.route import RouteProfile
from curveguard.warning import (
    UNKNOWN,
    Level,
    PlanFacts,
    Screen,
    WarningConfig,
    WarningState,
    clear_ahead,
    holds_danger,
    plan_facts,
    plan_level,
    screen_facts,
    screens_under,
)

NO_POSITION, TOO_SLOW, NOT_PLANNED = "no position", "too slow to plan", "not planned"
"""Statuses of frames without a plan: no position yet (or a GPS gap), slower than the policy's
minimum speed, a start state the model cannot plan from (``not planned: why``)."""
FAILED_FACTS = PlanFacts(SolveStatus.FAILED, math.nan, {}, math.nan, math.nan)
"""What the rule reads of a solve that raised (no plan): danger."""
TOO_SLOW_MPS = 2.0
"""No plan below this speed whatever the policy's minimum, m/s (the model's domain)."""
DEAD_RECKONING = "dead reckoning"
"""The status of a frame whose plan starts from a position dead-reckoned too long past the last fix
(:attr:`StreamOptions.judged_fix_age_s`) and reads safe: not judged."""
BEHIND = "behind"
"""The status of a frame a live loop computed late, behind a newer one: the last plan's level holds
(or, with none, the frame is not judged) and only the newest frame is planned."""
SCREENED = "clear ahead"
"""The status of a frame judged safe without a plan: a calm start on a road ahead that cannot ask
the plan to brake (:mod:`curveguard.warning.screen`)."""
HELD = "between plans"
"""The status of a frame that falls between two plans (``plan_period_s``): the last plan's level
holds, passed through the warning policy with the frame's own speed."""


def _plannable(problem: PlanProblem, options: PlannerOptions) -> bool:
    """Whether the planner takes the problem's start state (:func:`check_start_state`)."""
    try:
        check_start_state(problem, options)
    except StartStateError:
        return False
    return True


@dataclass(frozen=True)
class StreamOptions:
    horizon_m: float = 300.0
    """Look-ahead of each plan, m (200–500 is the paper's range)."""
    ds_m: float = 2.0
    """Planner grid step, m."""
    estimator: EstimatorOptions = field(default_factory=EstimatorOptions)
    warning: WarningConfig = field(default_factory=WarningConfig)
    """The warning decision and policy (:mod:`curveguard.warning`), the same as every other path's."""
    lane_width_m: float | None = None
    """Overrides the map's lane width."""
    max_offset_m: float = 1.6
    """Lane offsets beyond this (m) are not believed: the lane centre is used instead."""
    limit_policy: str = "tolerant"
    """``map``: plan against the map's speed limits as the paper does, so riding over the limit is by
    itself a warning; ``tolerant``: limits below the rider's current speed (plus
    ``limit_margin_mps``, plus ``limit_headroom_s`` of the current acceleration) are raised to it, so
    only what the road's geometry demands warns (a speed estimated from 1 Hz fixes wanders by metres
    per second, which against a hard limit raises false alarms)."""
    limit_margin_mps: float = 1.0
    limit_headroom_s: float = 3.0
    """Seconds of the rider's current (positive) acceleration added to a raised limit, s: without
    it, a rider accelerating past the map's limit meets a raised limit at once, and the plan's
    sharp cut of the throttle reads as a warning."""
    plan_period_s: float = 0.2
    """Time between two plans, s (0 … 1; 0 plans every frame). Frames in between keep the last
    plan's level (status ``between plans``): at 10 Hz frames the default plans at 5 Hz, which
    halves the planning time; a plan is 300 m of road, so 0.1 s more of age moves its start by
    about 2 m at 20 m/s."""

    screen: Screen | None = None
    """Frames whose road ahead cannot ask the plan to brake are safe without a solve
    (:mod:`curveguard.warning.screen`; ``AnalyzeOptions.screen`` sets it, off by default) under a
    warning rule the screen applies to (:func:`~curveguard.warning.screens_under`); None (the
    default, and the live loop's): every frame due a plan is solved, and each plan warm-starts the
    next."""
    judged_fix_age_s: float = 1.5
    """A plan from a position dead-reckoned longer than this past the last fix, s (or 1.5 of the
    receiver's intervals between fixes, where it logs more slowly) may warn but cannot call the road
    safe: such a frame shows the warning already shown or unknown (status ``dead reckoning``). The
    position itself stays valid up to the estimator's ``max_fix_age_s``."""

    def __post_init__(self) -> None:
        if not 0.0 <= self.plan_period_s <= 1.0:
            raise InputError(f"the time between plans must lie in 0 … 1 s, not {self.plan_period_s:g} s")


@dataclass(frozen=True, eq=False)
class FrameResult:
    time_s: float
    s_m: float
    speed_mps: float
    accel_mps2: float
    lane_offset_m: float
    roll_rad: float
    n_m: float
    lat: float
    lon: float
    way_id: int
    curvature: float
    grade: float
    lane_width_m: float
    speed_limit_mps: float
    level: str
    raw_level: str
    jerk_now_mps3: float
    status: str
    solve_ms: float
    gps_valid: bool
    vision_valid: bool
    plan: PlanSolution | None = field(default=None, repr=False)


@dataclass(eq=False)
class SensorFeed:
    """A ride's recorded GPS fixes, accelerometer means (each window's mean at its end, with its
    sample count) and gyroscope roll-rate means, fed into a :class:`RideStream` up to each frame's
    time in time order — as a live receiver and sensor would have delivered them (at equal times a
    fix first, then the accelerometer, then the gyroscope). Times on the video's clock, s."""

    fix_time_s: NDArray[np.float64]
    lat: NDArray[np.float64]
    lon: NDArray[np.float64]
    speed_mps: NDArray[np.float64]
    accel_time_s: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    accel_mps2: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    accel_count: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    gyro_time_s: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    roll_rate_rps: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    _next: list[int] = field(default_factory=lambda: [0, 0, 0], init=False, repr=False)

    def feed(self, stream: RideStream, until_s: float) -> None:
        """Push every fix and sensor mean not later than ``until_s`` not yet pushed."""
        times = (self.fix_time_s, self.accel_time_s, self.gyro_time_s)
        while True:
            heads = [t[k] if k < t.size else math.inf for t, k in zip(times, self._next, strict=True)]
            which = int(np.argmin(heads))  # the first of equal times: fix, accelerometer, gyroscope
            t = float(heads[which])
            if t > until_s:
                return
            k = self._next[which]
            if which == 0:
                stream.push_fix(t, float(self.lat[k]), float(self.lon[k]), float(self.speed_mps[k]))
            elif which == 1:
                stream.push_accel(t, float(self.accel_mps2[k]), int(self.accel_count[k]))
            else:
                stream.push_roll_rate(t, float(self.roll_rate_rps[k]))
            self._next[which] += 1


@dataclass(eq=False)
class QueuedFeed:
    """The live counterpart of :class:`SensorFeed`: fixes and sensor means appended as they arrive
    (each stream in time order), fed into a :class:`RideStream` by the same rule — every item not
    later than the frame's time, at equal times a fix first, then the accelerometer, then the
    gyroscope. Times on the stream's clock, s."""

    fixes: deque[tuple[float, float, float, float]] = field(default_factory=deque)
    """(time s, lat, lon, speed m/s)."""
    accel: deque[tuple[float, float, int]] = field(default_factory=deque)
    """(window end s, forward specific force mean m/s², sample count)."""
    gyro: deque[tuple[float, float]] = field(default_factory=deque)
    """(window end s, roll-rate mean rad/s)."""

    @property
    def queues(self) -> tuple[deque[Any], deque[Any], deque[Any]]:
        """The fixes, accelerometer and gyroscope queues, in the order of equal times."""
        return self.fixes, self.accel, self.gyro

    def feed(self, stream: RideStream, until_s: float) -> None:
        """Push, and drop, every item not later than ``until_s``."""
        queues = self.queues
        while True:
            heads = [q[0][0] if q else math.inf for q in queues]
            which = int(np.argmin(heads))  # the first of equal times: fix, accelerometer, gyroscope
            if heads[which] > until_s:
                return
            item = queues[which].popleft()
            if which == 0:
                stream.push_fix(*item)
            elif which == 1:
                stream.push_accel(*item)
            else:
                stream.push_roll_rate(*item)


GYRO_MAX_AGE_S = 0.25
"""How long a gyroscope roll rate stands for the bike's, s."""


STREAM_MAX_ITER = 150
"""Iteration bound of each solve in a receding-horizon loop, live or offline."""

STREAM_RTI_STEPS = 2
"""SQP steps of each real-time iteration (solver ``rti``) in a ride's loop, whose plans are 0.2 s
apart and start from noisy estimates (one, the planner's default, suits a 10 Hz loop that follows its
own plans); the live latency with it is in BENCHMARKS.md "On the bike"."""


def _stream_options(max_iter: int, options: dict[str, Any]) -> PlannerOptions:
    if options.get("solver") == "rti":
        options = {"rti_steps": STREAM_RTI_STEPS, **options}
    return PlannerOptions(max_iter=max_iter, **options)


def offline_planner(max_iter: int = STREAM_MAX_ITER, **options: Any) -> Planner:
    """The planner for offline analyses (``analyze``, ``demo``, benchmarks): IPOPT (or the solver
    named, ``solver="rti"`` with :data:`STREAM_RTI_STEPS` steps) bounded by iterations alone, so
    that the same ride gives the same plans on any machine under any load (a solve that reaches the
    bound is not judged). Further keyword arguments are :class:`PlannerOptions` fields
    (``slope=False``, …)."""
    return Planner(_stream_options(max_iter, options))


def live_planner(deadline_s: float = 0.3, max_iter: int = STREAM_MAX_ITER, **options: Any) -> Planner:
    """The planner for a live loop: as :func:`offline_planner`, and each solve also bounded by a
    wall-clock deadline (s), so that the latency per frame is bounded. A plan that misses it has
    status ``deadline missed`` and is not judged: its frame is never shown as safe."""
    return Planner(_stream_options(max_iter, {"deadline_s": deadline_s, **options}))


class RideStream:
    """Warnings for one ride along a route, one frame at a time; ``camera`` is the forward camera
    (its height h_c places the contact point)."""

    def __init__(
        self,
        route: RouteProfile,
        to_xy: Callable[
            [NDArray[np.float64], NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]
        ],
        planner: Planner,
        vehicle: Vehicle = Vehicle(),
        weights: CostWeights = CostWeights(),
        options: StreamOptions = StreamOptions(),
        camera: Camera = Camera(),
    ) -> None:
        self.route, self.to_xy, self.planner = route, to_xy, planner
        self.vehicle, self.weights, self.options, self.camera = vehicle, weights, options, camera
        x, y = to_xy(route.lon, route.lat)
        self.projector = RouteProjector(route.profile.s_m, np.asarray(x), np.asarray(y))
        self.track = AlongTrackFilter(options.estimator)
        self.roll = LowPass(options.estimator.roll_tau_s)
        self.offset = LowPass(options.estimator.offset_tau_s)
        self.contact = LowPass(options.estimator.offset_tau_s)
        """The contact point's n, for its rate: the heading (ṅ = u·sin α, DESIGN §3)."""
        self.warning = WarningState(options.warning.policy)
        applies = options.screen is not None and screens_under(options.warning)
        self._screen = options.screen if applies else None
        """The screen in use: the option's, where the warning rule is one it applies to."""
        self._last_plan: PlanSolution | None = None
        self._last_plan_s = math.nan
        self._last_raw: Level | None = None
        self._last_hold = False
        self._last_jerk = math.nan
        self._planned_at = -math.inf
        self.off_route = 0
        """Fixes in a row too far from the route to be used."""
        self._gyro: tuple[float, float] | None = None
        """The last gyroscope roll rate: (time s, rate rad/s)."""

    def push_fix(self, time_s: float, lat: float, lon: float, speed_mps: float = math.nan) -> bool:
        """Feed one fix (time on the video's clock); False if it was too far from the route."""
        x, y = self.to_xy(np.array([lon]), np.array([lat]))
        opts = self.options.estimator
        pred = self.track.predict_s(time_s)
        if pred is None or time_s - self.track.last_fix_t > opts.max_fix_age_s:
            s, d = self.projector.project(float(x[0]), float(y[0]))
        else:
            s_pred, s_pred_sigma = pred
            # the fix's own error plus the prediction's, floored: a wrong prior must not hold on
            sigma_s = max(math.hypot(s_pred_sigma, opts.gps_sigma_m), 5.0)
            s, d = self.projector.project(
                float(x[0]), float(y[0]), s_pred - opts.search_back_m, s_pred + opts.search_ahead_m,
                prior=(s_pred, sigma_s, opts.gps_sigma_m),
            )  # fmt: skip
        if d > opts.max_offroute_m:
            self.off_route += 1
            return False
        self.off_route = 0
        prof = self.route.profile
        kappa = float(np.interp(s, prof.s_m, prof.curvature))
        sigma_s = opts.gps_sigma_m * (1.0 + opts.bend_inflation * opts.gps_sigma_m * abs(kappa))
        self.track.update(time_s, s, speed_mps / self._line_factor_at(s), sigma_s)
        return True

    def _line_factor_at(self, s_m: float) -> float:
        """1 − nκ at arc length ``s_m`` with the lateral offset estimated so far (the lane centre
        before any): the receiver's speed and the accelerometer are the bike's over the ground, the
        filter's rates the reference line's, ṡ = u / (1 − nκ) (DESIGN §3 with α ≈ 0). A bike on the
        inside of a hairpin covers more of the line than it rides; without this the arc length
        drifts by metres per bend."""
        prof = self.route.profile
        kappa = float(np.interp(s_m, prof.s_m, prof.curvature))
        width = self.options.lane_width_m or float(np.interp(s_m, prof.s_m, prof.width_m))
        n = width / 2 + (self.offset.value if math.isfinite(self.offset.value) else 0.0)
        return self._ground_factor(n, kappa)

    def push_accel(self, time_s: float, forward_mps2: float, n_samples: int = 1) -> None:
        """Feed the accelerometer: the mean of ``n_samples`` readings of its forward axis (specific
        force, m/s², ``imu.csv``) up to ``time_s``. Less g·grade of the road where the bike is, it
        measures u̇ (DESIGN §3: the forward specific force is a_x = u̇ + g·grade), turned into the
        reference line's rate like the receiver's speed."""
        pred = self.track.predict_s(time_s)
        if pred is None or not math.isfinite(forward_mps2) or n_samples < 1:
            return
        prof = self.route.profile
        s = float(np.clip(pred[0], prof.s_m[0], prof.s_m[-1]))
        grade = float(np.interp(s, prof.s_m, prof.grade))
        sigma = self.options.estimator.imu_noise_mps2 / math.sqrt(n_samples)
        u_dot = forward_mps2 - GRAVITY_MPS2 * grade
        self.track.update_accel(time_s, u_dot / self._line_factor_at(s), sigma)

    def push_roll_rate(self, time_s: float, roll_rate_rps: float) -> None:
        """Feed the gyroscope: its mean rate about the forward axis up to ``time_s``, rad/s (``gx``
        of ``imu.csv``). For :data:`GYRO_MAX_AGE_S` after it, plans start from it as the roll rate
        instead of the rate of the filtered camera roll, which lags by the filter's time constant."""
        if math.isfinite(roll_rate_rps):
            self._gyro = (time_s, roll_rate_rps)

    def _roll_rate(self, time_s: float) -> float:
        """The roll rate the plan starts from, rad/s: the gyroscope's where recent, else the rate
        of the filtered roll."""
        if self._gyro is not None and 0.0 <= time_s - self._gyro[0] <= GYRO_MAX_AGE_S:
            return self._gyro[1]
        return self.roll.rate

    def push_observation(
        self, time_s: float, lane_offset_m: float, roll_rad: float, plan: bool = True
    ) -> FrameResult:
        """One frame whose LNet/RNet outputs are known (NaN where there are none). ``plan=False``:
        a live loop behind its frames keeps the last plan's level here instead of planning (status
        ``behind``; unjudged where there is none)."""
        prof = self.route.profile
        s, s_rate, s_accel, gps_ok = self.track.state(time_s)
        vision_ok = (
            math.isfinite(lane_offset_m)
            and math.isfinite(roll_rad)
            and abs(lane_offset_m) <= self.options.max_offset_m
        )
        roll = self.roll(roll_rad if math.isfinite(roll_rad) else 0.0, time_s)
        offset = self.offset(lane_offset_m if vision_ok else 0.0, time_s)
        s_clip = float(np.clip(s, prof.s_m[0], prof.s_m[-1])) if math.isfinite(s) else float(prof.s_m[0])
        here = prof.at(np.array([s_clip]))
        width = self.options.lane_width_m or float(here["width_m"][0])
        grade = float(here["grade"][0])
        h = self.camera.height_m
        n = width / 2 + offset - h * math.sin(roll)
        if vision_ok:
            # the heading is the contact point's drift, not the camera's: leaning moves the camera
            # sideways by h·cos φ·φ̇ more, which read as heading asks the plan for a swerve
            self.contact(width / 2 + lane_offset_m - h * math.sin(roll_rad), time_s)
        # the filter runs on the reference line's arc length; the bike's own speed is ṡ·(1 − nκ)
        ground = self._ground_factor(n, float(here["curvature"][0]))
        u, a_meas = s_rate * ground, s_accel * ground
        idx = min(int(np.searchsorted(prof.s_m, s_clip)), prof.s_m.size - 1)
        common: dict[str, Any] = {
            "time_s": time_s,
            "s_m": s,
            "speed_mps": u,
            "accel_mps2": a_meas,
            "lane_offset_m": lane_offset_m,
            "roll_rad": roll,
            "n_m": n,
            "lat": float(self.route.lat[idx]),
            "lon": float(self.route.lon[idx]),
            "way_id": int(self.route.way_id[idx]),
            "curvature": float(here["curvature"][0]),
            "grade": grade,
            "lane_width_m": width,
            "speed_limit_mps": float(here["speed_limit_mps"][0]),
            "gps_valid": gps_ok,
            "vision_valid": vision_ok,
        }
        if not gps_ok or u < max(self.options.warning.policy.min_speed_mps, TOO_SLOW_MPS):
            self._last_raw = None
            level = self.warning.update(time_s, Level.SAFE, 0.0)
            why = NO_POSITION if not gps_ok else TOO_SLOW
            return FrameResult(
                **common,
                level=UNKNOWN if not gps_ok else str(level),
                raw_level=UNKNOWN,
                jerk_now_mps3=math.nan,
                status=why,
                solve_ms=0.0,
            )
        stale = time_s - self.track.last_fix_t > max(
            self.options.judged_fix_age_s, 1.5 * self.track.fix_interval_s
        )
        between = time_s - self._planned_at < self.options.plan_period_s - 1e-3
        if self._last_raw is not None and (between or not plan):
            if stale and self._last_raw == Level.SAFE:
                return self._unjudged(common, DEAD_RECKONING, self._last_jerk, 0.0)
            level = self.warning.update(time_s, self._last_raw, u, self._last_hold)
            return FrameResult(
                **common, level=str(level), raw_level=str(self._last_raw),
                jerk_now_mps3=self._last_jerk, status=HELD if between else BEHIND, solve_ms=0.0,
            )  # fmt: skip
        if not plan:
            return self._unjudged(common, BEHIND, math.nan, 0.0)
        alpha = float(np.clip(self.contact.rate / max(u, 1.0), -0.15, 0.15)) if vision_ok else 0.0
        state = RiderState(
            n=float(np.clip(n, 0.05, width - 0.05)),
            heading=alpha,
            roll=float(np.clip(roll, -1.0, 1.0)),
            speed=float(u),
            yaw_rate=GRAVITY_MPS2 * math.tan(float(np.clip(roll, -1.0, 1.0))) / u,
            roll_rate=float(np.clip(self._roll_rate(time_s), -1.0, 1.0)),
            accel=float(np.clip(a_meas + GRAVITY_MPS2 * grade, -8.0, 6.0)),
        )
        road = prof.ahead(s_clip, self.options.horizon_m, self.options.ds_m, pad=True)
        if self.options.lane_width_m is not None:
            road = road.with_(width_m=np.full(road.n_samples, self.options.lane_width_m))
        if self.options.limit_policy == "tolerant":
            raised = u + self.options.limit_margin_mps + self.options.limit_headroom_s * max(a_meas, 0.0)
            road = road.with_(speed_limit_mps=np.maximum(road.speed_limit_mps, raised))
        problem = PlanProblem(road, state, self.vehicle, self.weights)
        if (
            self._screen is not None
            and not stale  # a dead-reckoned position cannot call the road safe: solved as before
            and _plannable(problem, self.planner.options)  # else refused below, as without the screen
            and clear_ahead(
                screen_facts(problem, self.options.warning.brake_window_s, self._head_height_m),
                self._screen,
            )
        ):
            return self._screened(common, time_s, u)
        t0 = time.perf_counter()
        try:
            warm = self._last_plan
            shift = s_clip - self._last_plan_s if warm is not None else 0.0
            sol = self.planner.solve(problem, warm_start=warm, shift_m=shift)
        except SolverError:
            # the solver stopped with an error (a NaN in the model, …): no optimum, by the one rule
            return self._failed(common, time_s, u, 1000 * (time.perf_counter() - t0))
        except StartStateError as exc:
            # not judged: a warning already shown stays, nothing is shown as safe
            return self._unjudged(common, f"{NOT_PLANNED}: {exc}", math.nan, 0.0)
        ms = 1000 * (time.perf_counter() - t0)
        self._last_plan, self._last_plan_s = (sol, s_clip) if sol.solved else (None, math.nan)
        facts = plan_facts(sol, self.options.warning)
        raw = plan_level(facts, self.options.warning)
        if raw is None:
            # cut short by the deadline or the iteration bound: not judged. The next frame plans anew.
            return self._unjudged(common, str(sol.status), sol.jerk_now_mps3, ms, sol)
        if stale and raw == Level.SAFE:
            return self._unjudged(common, DEAD_RECKONING, sol.jerk_now_mps3, ms, sol)
        self._last_raw, self._planned_at, self._last_jerk = raw, time_s, sol.jerk_now_mps3
        self._last_hold = holds_danger(facts, self.options.warning)
        level = self.warning.update(time_s, raw, u, self._last_hold)
        return FrameResult(
            **common,
            level=str(level),
            raw_level=str(raw),
            jerk_now_mps3=sol.jerk_now_mps3,
            status=str(sol.status),
            solve_ms=ms,
            plan=sol,
        )

    @property
    def _head_height_m(self) -> float:
        """The rider's head height over the road for the lane's roll-dependent limits, m (0 where
        the planner does not impose them)."""
        return self.vehicle.rider_height if self.planner.options.roll_lane_limits else 0.0

    def _screened(self, common: dict[str, Any], time_s: float, u: float) -> FrameResult:
        """A frame safe without a plan (:data:`SCREENED`), passed through the policy as a safe plan
        is. The next solve starts cold: the last plan lies behind."""
        self._last_plan, self._last_plan_s = None, math.nan
        self._last_raw, self._planned_at, self._last_jerk = Level.SAFE, time_s, math.nan
        self._last_hold = False
        level = self.warning.update(time_s, Level.SAFE, u, False)
        return FrameResult(
            **common, level=str(level), raw_level=str(Level.SAFE), jerk_now_mps3=math.nan,
            status=SCREENED, solve_ms=0.0,
        )  # fmt: skip

    def _unjudged(
        self, common: dict[str, Any], status: str, jerk: float, ms: float, plan: PlanSolution | None = None
    ) -> FrameResult:
        """A frame that could not be judged: a warning already shown stays, nothing is shown as
        safe (:meth:`~curveguard.warning.WarningState.unjudged`)."""
        self._last_raw = None
        return FrameResult(
            **common, level=self.warning.unjudged(), raw_level=UNKNOWN, jerk_now_mps3=jerk,
            status=status, solve_ms=ms, plan=plan,
        )  # fmt: skip

    def _failed(self, common: dict[str, Any], time_s: float, u: float, ms: float) -> FrameResult:
        """A frame whose solve raised: no plan, judged by the one rule on :data:`FAILED_FACTS`
        (danger) and passed through the policy."""
        self._last_plan = None
        raw = plan_level(FAILED_FACTS, self.options.warning) or Level.DANGER
        self._last_raw, self._planned_at, self._last_jerk = raw, time_s, math.nan
        self._last_hold = False
        level = self.warning.update(time_s, raw, u)
        return FrameResult(
            **common, level=str(level), raw_level=str(raw), jerk_now_mps3=math.nan,
            status=str(FAILED_FACTS.status), solve_ms=ms,
        )  # fmt: skip

    @staticmethod
    def _ground_factor(n_m: float, curvature: float) -> float:
        """1 − nκ: the bike's speed over the reference line's rate of arc length (kept ≥ 0.2)."""
        return max(1.0 - n_m * curvature, 0.2)

    def push_lean(self, time_s: float, lean: TrackLean, plan: bool = True) -> FrameResult:
        """One frame of a ride without a camera: the rider at the lane centre (the contact point
        there, so the camera's offset is h_c·sin φ), leaning as ``lean`` says at the estimated
        speed and the curvature where the rider is (:mod:`curveguard.pipeline.lean`)."""
        prof = self.route.profile
        s, u, _, _ = self.track.state(time_s)
        here = float(np.clip(s, prof.s_m[0], prof.s_m[-1])) if math.isfinite(s) else float(prof.s_m[0])
        roll = lean.at(time_s, u, float(np.interp(here, prof.s_m, prof.curvature)))
        return self.push_observation(time_s, self.camera.height_m * math.sin(roll), roll, plan)

    def push_frame(self, time_s: float, frame: NDArray[np.uint8], perception: FramePerception) -> FrameResult:
        """One video frame: the perception (LNet and RNet, as
        :class:`~curveguard.perception.infer.Perception`) run on it, then :meth:`push_observation`."""
        offsets, rolls = perception.predict([frame])
        return self.push_observation(time_s, float(offsets[0]), float(rolls[0]))
