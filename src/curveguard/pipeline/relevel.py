"""The warning of a ride decided again for another configuration, without planning again.

:func:`log_frames` keeps, per frame of the live path, what the warning decision reads of its plan
(:class:`~curveguard.warning.PlanFacts`) as plain columns; :func:`relevel` replays the frames
through the one rule (:func:`~curveguard.warning.plan_level`) and the policy
(:class:`~curveguard.warning.WarningState`) exactly as :class:`~curveguard.pipeline.stream.RideStream`
does. The plans do not depend on the warning configuration (only the frames after one that was not
judged are planned at once rather than held, and that does not depend on it either), so a replay
under configuration B of a ride run under A gives the levels a run under B shows
(``tests/pipeline/test_relevel.py``) — as long as B reads the plans as A logged them: the same
``brake_window_s`` and ``act_accel_for_s`` (or another time to act given per frame), and a minimum
speed no lower than A's (frames slower than A's were not planned), and A's ``act_brake_mps2``
unless the log holds the time to act for B's too (:func:`log_frames`' ``also_brake_mps2``).
:func:`relevel` refuses a configuration that breaks this. Benchmarks study policies this way at
the cost of a loop.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from curveguard.errors import InputError
from curveguard.pipeline.stream import (
    DEAD_RECKONING,
    HELD,
    NO_POSITION,
    NOT_PLANNED,
    SCREENED,
    TOO_SLOW,
    TOO_SLOW_MPS,
    FrameResult,
)
from curveguard.planning.ocp import SLACK_NAMES
from curveguard.planning.status import SolveStatus
from curveguard.warning import (
    UNKNOWN,
    Level,
    PlanFacts,
    WarningConfig,
    WarningState,
    holds_danger,
    plan_facts,
    plan_level,
    screens_under,
)

LOGGED = ("time", "speed", "level", "raw", "status", "jerk", "min_accel", "t_act",
          *(f"viol_{k}" for k in SLACK_NAMES), "run_min_speed_mps", "run_brake_window_s",
          "run_act_accel_for_s", "run_act_brake_mps2")  # fmt: skip
"""The columns of :func:`log_frames` (besides the times to act of ``also_brake_mps2``)."""


def time_to_act_column(brake_mps2: float) -> str:
    """The name of :func:`log_frames`' column of the time to act for ``act_brake_mps2 = brake_mps2``.

    >>> time_to_act_column(2.5), time_to_act_column(math.inf)
    ('t_act_brake2.5', 't_act_brakeinf')
    """
    return f"t_act_brake{brake_mps2:g}"


def log_frames(
    results: list[FrameResult], config: WarningConfig, also_brake_mps2: tuple[float, ...] = ()
) -> dict[str, NDArray]:
    """Per frame: time (s), speed (m/s), the shown and raw levels, the status, and of its plan (NaN
    without one) the facts under ``config`` (its ``brake_window_s``, ``act_accel_for_s`` and
    ``act_brake_mps2``): j_x*(0)
    ``jerk``, the lowest acceleration within the brake window ``min_accel``, the time to act
    ``t_act``, each limit's excess ``viol_<limit>``; and the run's minimum speed, brake window and
    time an acceleration is kept and braking the time to act is for (``run_*``, per frame); and for
    each of ``also_brake_mps2`` (m/s², inf allowed) the time to act under that ``act_brake_mps2``
    (:func:`time_to_act_column`), so that a replay may choose it (a finite one only where
    ``config.act_accel_for_s`` is 0 or inf, the only ones a braking's time to act knows; the others
    are left out). Frames must keep their plans (``plan``); ``config`` must be the one the frames were
    run with."""
    known = config.act_accel_for_s in (0.0, math.inf)
    extra = {
        time_to_act_column(b): replace(config, act_brake_mps2=b)
        for b in also_brake_mps2
        if known or not math.isfinite(b)
    }
    cols: dict[str, list] = {k: [] for k in (*LOGGED, *extra)}
    for r in results:
        facts = plan_facts(r.plan, config) if r.plan is not None else None
        row = {
            "time": r.time_s, "speed": r.speed_mps, "level": r.level, "raw": r.raw_level,
            "status": r.status, "jerk": r.jerk_now_mps3,
            "min_accel": facts.min_accel_mps2 if facts else math.nan,
            "t_act": facts.time_to_act_s if facts else math.nan,
            **{f"viol_{k}": facts.violation.get(k, 0.0) if facts else math.nan for k in SLACK_NAMES},
            "run_min_speed_mps": max(config.policy.min_speed_mps, TOO_SLOW_MPS),
            "run_brake_window_s": config.brake_window_s, "run_act_accel_for_s": config.act_accel_for_s,
            "run_act_brake_mps2": config.act_brake_mps2,
            **{k: plan_facts(r.plan, c).time_to_act_s if r.plan is not None else math.nan
               for k, c in extra.items()},
        }  # fmt: skip
        for key, value in row.items():
            cols[key].append(value)
    return {k: np.asarray(v) for k, v in cols.items()}


def relevel(
    log: dict[str, NDArray],
    config: WarningConfig,
    time_to_act_s: NDArray | None = None,
    extra_danger: NDArray | None = None,
) -> NDArray:
    """The shown levels of logged frames (:func:`log_frames`) under ``config``, frame by frame as
    the live path decides them (none for a log of no frames): a frame between plans holds the last
    plan's level; one without a position or too slow to plan tells the policy "safe" at a
    standstill; one not planned or not judged shows
    :meth:`~curveguard.warning.WarningState.unjudged`; one screened as clear ahead is a safe plan
    (under any configuration the screen applies to, :func:`~curveguard.warning.screens_under`; the
    others are refused). The time to act is the one logged for ``config``'s ``act_brake_mps2``
    (the run's own, or a column of :func:`log_frames`' ``also_brake_mps2``); ``time_to_act_s`` (per
    frame) replaces it (e.g. another ``act_accel_for_s``; 0 or inf to open or shut the gate).
    ``extra_danger`` (per frame) raises a judged frame to danger (another rule's trigger)."""
    if np.asarray(log["time"]).size == 0:
        return np.asarray([], dtype=str)
    _check_replayable(log, config, time_to_act_s is not None)
    state = WarningState(config.policy)
    t_act = _time_to_act(log, config) if time_to_act_s is None else time_to_act_s
    extra = np.zeros(log["time"].size, bool) if extra_danger is None else extra_danger
    shown: list[str] = []
    last: Level | None = None
    hold = False
    for i, (t, u, status) in enumerate(zip(log["time"], log["speed"], log["status"], strict=True)):
        t, u = float(t), float(u) if np.isfinite(u) else 0.0
        if status in (NO_POSITION, TOO_SLOW):
            last = None
            level = str(state.update(t, Level.SAFE, 0.0))
            shown.append(UNKNOWN if status == NO_POSITION else level)
        elif status == HELD and last is not None:
            shown.append(str(state.update(t, last, u, hold)))
        elif status == SCREENED:  # safe without a plan, under any rule the screen applies to
            last, hold = (Level.DANGER if extra[i] else Level.SAFE), False
            shown.append(str(state.update(t, last, u, hold)))
        elif str(status).startswith(NOT_PLANNED):
            last = None
            shown.append(state.unjudged())
        elif status == DEAD_RECKONING:
            # judged safe by the run from a stale position, so not shown: its plan (if it had one)
            # decided again; still safe (or between plans after a safe one) it stays unjudged
            if np.isfinite(log["min_accel"][i]):
                facts = _facts(log, i, t_act, SolveStatus.OPTIMAL)
                last, hold = plan_level(facts, config), holds_danger(facts, config)
            if last is None or last == Level.SAFE:
                last = None
                shown.append(state.unjudged())
            else:
                shown.append(str(state.update(t, last, u, hold)))
        elif status not in _SOLVE_STATUSES:
            raise InputError(f"frame {i} has status {status!r}, which the live path does not write")
        else:
            facts = _facts(log, i, t_act, SolveStatus(status))
            raw = plan_level(facts, config)
            if raw is None:
                last = None
                shown.append(state.unjudged())
                continue
            last, hold = (Level.DANGER if extra[i] else raw), holds_danger(facts, config)
            shown.append(str(state.update(t, last, u, hold)))
    return np.asarray(shown)


_SOLVE_STATUSES = frozenset(str(x) for x in SolveStatus)


def _facts(log: dict[str, NDArray], i: int, t_act: NDArray, status: SolveStatus) -> PlanFacts:
    return PlanFacts(
        status, float(log["jerk"][i]), {k: float(log[f"viol_{k}"][i]) for k in SLACK_NAMES},
        float(log["min_accel"][i]), float(t_act[i]),
    )  # fmt: skip


def _time_to_act(log: dict[str, NDArray], config: WarningConfig) -> NDArray:
    """The logged time to act for ``config``'s ``act_brake_mps2``: the run's own, or a column of it
    for another braking (refused where there is none)."""
    run = float(log["run_act_brake_mps2"][0]) if "run_act_brake_mps2" in log else math.inf
    if run == config.act_brake_mps2:
        return log["t_act"]
    name = time_to_act_column(config.act_brake_mps2)
    if name not in log or float(name.removeprefix("t_act_brake")) != config.act_brake_mps2:
        raise InputError(
            f"the frames' time to act is for {_braking(run)}, and the log has none for "
            f"{_braking(config.act_brake_mps2)}: give the time to act"
        )
    return log[name]


def _braking(brake_mps2: float) -> str:
    return f"braking at {brake_mps2:g} m/s²" if math.isfinite(brake_mps2) else "the grip speed itself"


def _check_replayable(log: dict[str, NDArray], config: WarningConfig, own_time_to_act: bool) -> None:
    """Refuse a configuration whose levels the logged plans cannot tell (module docstring)."""
    if "run_brake_window_s" not in log:  # a log of earlier versions: taken as it comes
        return
    run = {k: float(log[f"run_{k}"][0]) for k in ("min_speed_mps", "brake_window_s", "act_accel_for_s")}
    if config.policy.min_speed_mps < run["min_speed_mps"] - 1e-9:
        raise InputError(
            f"the frames were planned down to {3.6 * run['min_speed_mps']:g} km/h only: a replay cannot "
            f"warn down to {3.6 * config.policy.min_speed_mps:g} km/h"
        )
    if not math.isclose(config.brake_window_s, run["brake_window_s"]):
        raise InputError(f"the frames were logged with a brake window of {run['brake_window_s']:g} s")
    if np.any(log["status"] == SCREENED) and not screens_under(config):
        # a run under this rule would have solved those frames: their plans are not in the log
        raise InputError(
            "frames screened as clear ahead are safe under the default warning rule and any that "
            "calls as much safe: a replay cannot warn more strictly than that"
        )
    if not own_time_to_act and not math.isclose(config.act_accel_for_s, run["act_accel_for_s"]):
        raise InputError(
            f"the frames' time to act keeps an acceleration {run['act_accel_for_s']:g} s: give the time "
            "to act for another one"
        )
