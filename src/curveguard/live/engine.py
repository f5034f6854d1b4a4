"""The live loop's core, without sockets or screens: timestamped fixes and IMU samples in, one
:class:`LiveFrame` per tick of the frame clock out.

Clock. Every time is on the GPS clock: seconds since the UTC of the first usable fix. Frames tick
every 1/``rate_hz`` on it from that fix, the grid ``analyze`` uses for a ride without a camera
(:func:`curveguard.pipeline.analyze.frame_times`). Between fixes the clock runs on the host's
monotonic clock from the latest fix's arrival (times ``clock_rate``: a replay served faster).

When a frame is computed. The frame at time t is computed once every source has delivered what it
will deliver up to t — the GPS's next fix is due after t (its interval read from the fixes), the IMU
has sent a sample at or after t — or, at the latest, when the clock reaches t + ``wait_s``. Its
inputs are then exactly those with times up to t, as ``analyze`` feeds them
(:class:`~curveguard.pipeline.stream.QueuedFeed`); data that arrive for a frame already computed
are counted as late and dropped. So a ride replayed at its own pace gives ``analyze``'s levels,
except where a plan missed the live deadline.

Faults. No usable fix for ``gps_lost_s``: the level is ``unknown`` (status ``GPS lost``), never
safe, until fixes come back. No road near the rider that runs his way: ``unknown``, status ``off
the map``. The road ahead is rebuilt before the rider nears its end and after ``off_route_fixes``
fixes in a row off it (:mod:`curveguard.live.road`); the new road's stream is given the last
``history_s`` of fixes and IMU means, and the warning state carries over.

Latency of a frame: from the arrival of the last datum it waited for (or the instant its time came,
where it waited for none) to its level, on the host's monotonic clock, ms.
"""

from __future__ import annotations

import datetime as dt
import math
import time
from collections import deque
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from curveguard.errors import InputError
from curveguard.live.frames import (
    CAMERA_LOST,
    CAMERA_NONE,
    CAMERA_OK,
    GPS_LOST,
    OFF_MAP,
    WAITING,
    LiveCounts,
    LiveFrame,
    LiveOptions,
    Vision,
    _Window,
)
from curveguard.live.imu import ImuSample
from curveguard.live.road import HORIZON, LiveRoad, heading_deg, horizon_road, off_map_message
from curveguard.params import Camera, CostWeights, Vehicle
from curveguard.pipeline.lean import TrackLean
from curveguard.pipeline.stream import FrameResult, QueuedFeed, RideStream, StreamOptions
from curveguard.road.curves import Curve, find_curves
from curveguard.sources.gps import fix_faults
from curveguard.warning import UNKNOWN

if TYPE_CHECKING:
    from curveguard.live.nmea import Fix
    from curveguard.planning import Planner
    from curveguard.road.elevation import Dem
    from curveguard.road.network import RoadNetwork


def warm_up(planner: Planner, options: StreamOptions) -> None:
    """Build the planner's problem for the live horizon before the ride (the first solve of a grid
    builds its NLP, seconds): one plan on a straight road at 15 m/s, and the solvers a warm start
    uses (the warm full solve; for a backend that steps, its real-time iteration, whose fallback is
    the cold solver already built)."""
    from curveguard.planning import PlanProblem, RiderState
    from curveguard.planning.backends import backend
    from curveguard.road.profile import RoadProfile

    n = round(options.horizon_m / options.ds_m)
    ones = np.ones(n + 1)
    road = RoadProfile.uniform(options.ds_m, 0.0 * ones, 0.0 * ones, 3.5 * ones, 25.0 * ones)
    planner.solve(PlanProblem(road, RiderState(n=1.75, speed=15.0)))
    planner.build(n, options.ds_m, "step" if backend(planner.options.solver).steps else "warm")


class LiveEngine:
    """Levels for a ride as it happens (module docstring). ``planned``: a road known before the
    ride (:func:`curveguard.live.road.planned_road`); without one, the most probable path."""

    def __init__(
        self,
        net: RoadNetwork,
        planner: Planner,
        *,
        dem: Dem | None = None,
        vehicle: Vehicle = Vehicle(),
        weights: CostWeights = CostWeights(),
        camera: Camera = Camera(),
        stream: StreamOptions = StreamOptions(),
        options: LiveOptions = LiveOptions(),
        planned: LiveRoad | None = None,
        imu: bool = False,
        clock_rate: float = 1.0,
        vision: Vision | None = None,
    ) -> None:
        self.net, self.planner, self.dem = net, planner, dem
        self.vehicle, self.camera, self.stream_options, self.options = vehicle, camera, stream, options
        self.weights = weights
        self.clock_rate = clock_rate
        self.imu_expected = imu
        self.vision = vision
        self.counts = LiveCounts()
        self.road: LiveRoad | None = planned
        self.stream: RideStream | None = self._stream(planned) if planned is not None else None
        self._curves: list[Curve] = find_curves(planned.route.profile, vehicle) if planned else []
        self.utc0: dt.datetime | None = None
        self.pending = QueuedFeed()
        self.history: deque[tuple[int, tuple[Any, ...]]] = deque()
        """(which queue, item) pushed already, the last ``history_s`` (0 fix, 1 accel, 2 gyro)."""
        self.lean = TrackLean()
        period = 1.0 / options.rate_hz
        self._accel, self._gyro = _Window(period), _Window(period)
        self._fixes: deque[tuple[float, float, float, float, float]] = deque(maxlen=12)
        """Recent usable fixes: (time s, lat, lon, speed m/s, course deg)."""
        self._clock: tuple[float, float] | None = None
        """(GPS-clock time s, host monotonic s) of the latest fix's arrival."""
        self._arrival = {"gps": -math.inf, "imu": -math.inf}
        self._imu_last_t = -math.inf
        self._tick = 0
        self._given_now: float | None = None
        self._done_t = -math.inf
        """The time of the last frame computed, s."""

    # --- input -----------------------------------------------------------------------------------

    def add_fix(self, fix: Fix, arrival_s: float) -> None:
        """A fix as it arrived (``arrival_s``: the host's monotonic clock, s)."""
        invalid, bad = fix_faults([fix.lat], [fix.lon], [3], [fix.hdop], self.options.max_hdop)
        if invalid[0] or bad[0]:
            self.counts.unusable_fixes += 1
            return
        if self.utc0 is None:
            self.utc0 = fix.utc
        t = (fix.utc - self.utc0).total_seconds()
        if (self._fixes and t <= self._fixes[-1][0]) or t <= self._done_t + 1e-9:
            self.counts.late += 1  # a repeat, out of order, or for a frame already computed
            return
        self.counts.fixes += 1
        self._fixes.append((t, fix.lat, fix.lon, fix.speed_mps, fix.course_deg))
        self.pending.fixes.append((t, fix.lat, fix.lon, fix.speed_mps))
        now = self.clock(arrival_s) if self._clock is not None else t
        self._clock = (max(t, now), arrival_s)
        self._arrival["gps"] = arrival_s

    def add_imu(self, sample: ImuSample, arrival_s: float) -> None:
        """An IMU sample as it arrived; ignored before the first fix (no clock to put it on)."""
        if self.utc0 is None:
            return
        t = (sample.utc - self.utc0).total_seconds()
        if t < self._done_t - 1e-9:
            self.counts.late += 1
            return
        self.counts.imu_samples += 1
        self._imu_last_t = max(self._imu_last_t, t)
        self._arrival["imu"] = arrival_s
        closed = self._accel.add(t, sample.forward_mps2)
        if closed is not None:
            self.pending.accel.append(closed)
        closed = self._gyro.add(t, sample.roll_rate_rps)
        if closed is not None:
            self.pending.gyro.append(closed[:2])
            self.lean.extend(gyro=(np.array([closed[0]]), np.array([closed[1]])))
        if math.isfinite(sample.roll_rad):
            self.lean.extend(logger=(np.array([t]), np.array([sample.roll_rad])))

    # --- the clock ---------------------------------------------------------------------------------

    def clock(self, mono_s: float) -> float:
        """The GPS clock at host time ``mono_s``, s (−inf before the first fix)."""
        if self._clock is None:
            return -math.inf
        t_ref, mono_ref = self._clock
        return t_ref + (mono_s - mono_ref) * self.clock_rate

    def _frame_time(self, k: int) -> float:
        return k * (1.0 / self.options.rate_hz)  # as numpy.arange steps: analyze's frame times

    def _ready(self, t: float, mono_s: float) -> tuple[bool, float, bool]:
        """Whether frame time ``t`` may be computed now, the host instant its inputs were complete
        (for its latency), and whether its wait ran out instead."""
        if not self._fixes or self.clock(mono_s) < t - 1e-9:
            return False, math.nan, False  # no clock yet, or the frame's time has not come
        came = self._clock[1] + (t - self._clock[0]) / self.clock_rate if self._clock else mono_s
        waits: list[float] = []
        last = self._fixes[-1][0]
        times = [f[0] for f in self._fixes]
        interval = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
        if not (t <= last + 1e-6 or t < last + interval - 0.5 / self.options.rate_hz):
            waits.append(math.inf)
        else:
            waits.append(self._arrival["gps"] if t <= last + 1e-6 else came)
        imu_on = self.imu_expected and (
            self._imu_last_t > t - self.options.imu_quiet_s or (self._imu_last_t == -math.inf and t < 5.0)
        )
        if imu_on:
            # a sample after t: the logger's lean at t is read between two samples, as analyze reads it
            waits.append(self._arrival["imu"] if self._imu_last_t > t else math.inf)
        if all(math.isfinite(w) for w in waits):
            return True, (max([came, *waits]) if math.isfinite(came) else max(waits)), False
        if self.clock(mono_s) >= t + self.options.wait_s:
            return True, mono_s, True  # waited out: its inputs are what came
        return False, math.nan, False

    # --- output ------------------------------------------------------------------------------------

    def poll(self, mono_s: float | None = None) -> list[LiveFrame]:
        """Every frame that can be computed now, in time order."""
        out: list[LiveFrame] = []
        # the waits run out against the instant of the call: a frame whose data came while the
        # frames before it were computed is not timed out for the engine's own delay
        now = time.monotonic() if mono_s is None else mono_s
        self._given_now = mono_s
        ready, since, waited = self._ready(self._frame_time(self._tick), now)
        while ready:
            t = self._frame_time(self._tick)
            self.counts.waited_out += int(waited)
            # the next frame's readiness does not hang on this one's: known before this is computed
            ready_next, since_next, waited_next = self._ready(self._frame_time(self._tick + 1), now)
            behind = self.options.catch_up and ready_next
            self._tick += 1
            self._done_t = t
            frame = self._step(t, since, plan=not behind)
            self.counts.frames += 1
            self.counts.skipped += int(behind)
            self.counts.deadline_missed += int(frame.missed_deadline)
            self.counts.behind += int(frame.latency_ms > 1000.0 / self.options.rate_hz)
            out.append(frame)
            ready, since, waited = ready_next, since_next, waited_next
        return out

    def _mono(self) -> float:
        """Now on the host's clock, or the instant :meth:`poll` was given."""
        return time.monotonic() if self._given_now is None else self._given_now

    def _latency_ms(self, since: float) -> float:
        """From ``since`` to now, ms."""
        return 1000.0 * max(self._mono() - since, 0.0)

    def next_due(self, mono_s: float) -> float:
        """The host instant by which the next frame will have been waited for, s (for a loop's sleep)."""
        if self._clock is None:
            return mono_s + 0.1
        t = self._frame_time(self._tick)
        if self.clock(mono_s) >= t:  # its time has come: it waits for its data at most wait_s
            t += self.options.wait_s
        return self._clock[1] + (t - self._clock[0]) / self.clock_rate

    def _step(self, t: float, since: float, plan: bool = True) -> LiveFrame:
        assert self.utc0 is not None  # frames tick only after the first fix
        utc = self.utc0 + dt.timedelta(seconds=t)
        last_fix = self._fixes[-1][0]
        if t - last_fix >= self.options.gps_lost_s - 1e-9:
            return self._none(t, utc, since, GPS_LOST)
        if self.stream is None or self._needs_road(t):
            note = self._build_road(t)
            if self.stream is None:
                return self._none(t, utc, since, note)
        stream = self.stream
        self._remember(t)
        self.pending.feed(stream, t)
        seen = self.vision() if self.vision is not None else None
        camera = CAMERA_NONE if self.vision is None else CAMERA_LOST
        if seen is not None and t - self.clock(seen[0]) <= self.options.camera_lost_s:
            camera = CAMERA_OK
            result = stream.push_observation(t, seen[1], seen[2], plan)
        else:  # no camera, or lost: the lane centre and the IMU's or the track's lean
            result = stream.push_lean(t, self.lean, plan)
        return replace(self._frame(t, utc, since, result), camera=camera)

    def _none(self, t: float, utc: dt.datetime, since: float, status: str) -> LiveFrame:
        self._drain(t)
        return LiveFrame(t, utc, UNKNOWN, status, self._latency_ms(since))

    def _drain(self, t: float) -> None:
        """Items up to ``t`` leave the queue for the history, unpushed (no stream to take them)."""
        for which, q in enumerate(self.pending.queues):
            while q and q[0][0] <= t:
                self.history.append((which, q.popleft()))
        self._trim(t)

    def _remember(self, t: float) -> None:
        """Before a feed: what goes in up to ``t`` joins the history too."""
        for which, q in enumerate(self.pending.queues):
            for item in q:
                if item[0] > t:
                    break
                self.history.append((which, item))
        self._trim(t)

    def _trim(self, t: float) -> None:
        while self.history and self.history[0][1][0] < t - self.options.history_s:
            self.history.popleft()

    # --- the road ------------------------------------------------------------------------------------

    def _needs_road(self, t: float) -> bool:
        stream, road = self.stream, self.road
        if stream is None or road is None:
            return True
        if stream.off_route >= self.options.off_route_fixes:
            return True
        if road.kind != HORIZON:
            return False  # a planned road is kept to its end, as analyze keeps the ride's route
        s, _, _, ok = stream.track.state(t)
        near_end = ok and s > road.length_m - self.options.renew_before_end_m
        return bool(near_end and road.length_m >= self.options.renew_before_end_m + 1.0)

    def _build_road(self, t: float) -> str:
        """Build the road ahead from the latest fix; the status to show where none could be."""
        _, lat, lon, speed, course = self._fixes[-1]
        heading = course if math.isfinite(course) and speed > 2.0 else math.nan
        if not math.isfinite(heading):
            for t0, lat0, lon0, *_ in reversed(self._fixes):
                if t - t0 > 10.0:
                    break
                far = math.hypot((lat - lat0) * 111e3, (lon - lon0) * 111e3 * math.cos(math.radians(lat)))
                if far >= 10.0:
                    heading = heading_deg(lat0, lon0, lat, lon)
                    break
        if not math.isfinite(heading):
            return WAITING
        try:
            road = horizon_road(
                self.net, lon, lat, heading, self.options.ahead_m, self.dem, self.road, self.options.behind_m
            )
        except InputError as exc:
            self.stream, self.road = None, None
            return f"{OFF_MAP}: {off_map_message(lat, lon, exc)}"
        old = self.stream
        self.road, self.stream = road, self._stream(road)
        self._curves = find_curves(road.route.profile, self.vehicle)
        self.counts.roads_built += 1
        if old is not None:
            self.stream.warning = old.warning  # the rider's warning goes on across roads
        replay = QueuedFeed()
        for which, item in self.history:
            replay.queues[which].append(item)
        replay.feed(self.stream, t)
        return HORIZON

    def _stream(self, road: LiveRoad) -> RideStream:
        opts, camera = self.stream_options, self.camera
        return RideStream(
            road.route, self.net.to_xy, self.planner, self.vehicle, self.weights, options=opts, camera=camera
        )

    def _frame(self, t: float, utc: dt.datetime, since: float, result: FrameResult) -> LiveFrame:
        plan = result.plan
        ahead: list[tuple[float, float, float, str]] = []
        if math.isfinite(result.s_m):
            for c in self._curves:
                if c.end_m >= result.s_m and c.start_m - result.s_m <= self.stream_options.horizon_m:
                    side = "right" if c.peak_curvature > 0 else "left"  # κ > 0 turns right (DESIGN §2)
                    radius = 1 / abs(c.peak_curvature)
                    ahead.append((c.start_m - result.s_m, c.end_m - result.s_m, radius, side))
        nxt = next(((a[0], a[2], a[3]) for a in ahead if a[0] >= 0.0), None)
        speed_plan: tuple[tuple[float, ...], tuple[float, ...]] = ((), ())
        target = math.nan
        if plan is not None:
            d = plan.s_m - plan.s_m[0]
            u = plan.states[:, 3]
            speed_plan = (tuple(np.round(d, 1).tolist()), tuple(np.round(u, 2).tolist()))
            target = float(np.interp(3.0 * max(result.speed_mps, 0.0), d, u))
        return LiveFrame(
            t, utc, result.level, result.status, self._latency_ms(since),
            replace(result, plan=None), nxt, tuple(ahead), speed_plan, target,
        )  # fmt: skip
