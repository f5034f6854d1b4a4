"""The one warning decision: a plan's level from what the plan says (DESIGN §3, §8).

Every path that turns a plan into a level calls :func:`plan_level` on the :class:`PlanFacts` of
:func:`plan_facts`, with one :class:`WarningConfig`: the live path (``RideStream``), ``plan``,
``analyze``, ``demo`` and the benchmarks (which log the facts and re-level them for other
configurations without planning again). The rule, in order:

1. A solve stopped by its iteration bound or its deadline is **not judged** (``None``): what could
   not be judged is never shown as safe.
2. A solve that found no optimum (infeasible, failed) is **danger**.
3. A plan that only exists by breaking a counted limit (``WarningConfig.limits``: by default the lane
   and the tyres' grip; riding over the speed limit alone is no curve warning) by more than
   ``violation_tol`` is **danger**.
4. Otherwise the paper's jerk rule on j_x*(0) (:func:`~curveguard.warning.levels.level_codes`) …
5. … where a plan that does not decelerate harder than ``brake_floor_mps2`` within
   ``brake_window_s`` is **safe** (a negative jerk that only eases off the throttle is no warning),
6. … and the jerk rule's danger is **caution** until the rider has at most ``act_within_s`` left to
   act (:func:`time_to_act_s`): by default before braking at ``act_brake_mps2`` (2 m/s²) would no
   longer keep him within every grip speed ahead, his point of no return for it
   (:func:`~curveguard.warning.kinematics.time_to_brake_s`); with ``act_brake_mps2`` inf, before
   keeping his speed (an acceleration for ``act_accel_for_s``) would carry him faster than a curve's
   grip speed (:func:`~curveguard.warning.kinematics.time_to_overspeed_s`).

A danger already shown is **held** (:func:`holds_danger`) while the plan still decelerates harder
than ``hold_brake_mps2`` within ``brake_window_s``: the jerk rule calls a rider who brakes enough
safe (j_x*(0) ≥ 0 once his braking is the plan's), and a warning that clears then tells him to stop
braking before he has slowed enough.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from curveguard.errors import InputError
from curveguard.params import GRAVITY_MPS2, WarningThresholds
from curveguard.planning.ocp import SLACK_NAMES
from curveguard.planning.status import SolveStatus
from curveguard.warning.kinematics import time_to_brake_s, time_to_overspeed_s
from curveguard.warning.levels import Level
from curveguard.warning.policy import WarningPolicy

if TYPE_CHECKING:
    from curveguard.planning.solver import PlanSolution


@dataclass(frozen=True)
class WarningConfig:
    """Everything the warning decision depends on; one value of it is used by every path."""

    thresholds: WarningThresholds = field(default_factory=WarningThresholds)
    """The jerk rule's caution and danger thresholds on j_x*(0), m/s³."""
    brake_floor_mps2: float = 0.0
    """A plan warns only if it decelerates harder than this within ``brake_window_s``, m/s² (>= 0)."""
    brake_window_s: float = 3.0
    """How far ahead (at the present speed) the plan's deceleration is looked for, s (> 0)."""
    act_within_s: float = 6.0
    """The jerk rule's danger is shown once the rider has at most this long to act
    (:func:`time_to_act_s`; by default before his point of no return for braking at
    ``act_brake_mps2``), s (> 0; inf: always)."""
    act_accel_for_s: float = 0.0
    """How long a rider accelerating now is taken to go on accelerating in the time to act, s (>= 0;
    0: he holds his speed from now; a deceleration always counts). With a finite
    ``act_brake_mps2`` only 0 (he holds his speed) and inf (he keeps his acceleration) are known."""
    act_brake_mps2: float = 2.0
    """The braking the time to act is measured for, m/s² (> 0): the time left before braking at it
    (or at his present deceleration, where harder) would no longer keep the rider within every grip
    speed ahead; inf: the time before his speed would exceed one (:func:`time_to_act_s`).
    2 m/s² with ``act_within_s`` 6 s was chosen on the tuning rides by a rule fixed before the
    replays were read: of the (b, T) that warn in time and hold the floor as often as the previous
    default (inf, 8 s), the least nuisance (``benchmarks/tune_warnings.py``), kept because the
    closed loop on the same rides made at least as many dangerous approaches safe and no clearly
    safe one dangerous (``benchmarks/eval_closed_loop.py``; BENCHMARKS.md "Warnings")."""
    hold_brake_mps2: float = 0.5
    """A danger shown is held while the plan decelerates harder than this within ``brake_window_s``,
    m/s² (>= 0; inf: never held, the jerk rule alone clears it). Chosen on the tuning rides of
    ``benchmarks/eval_warnings.py`` by ``benchmarks/tune_warnings.py``'s rule (BENCHMARKS.md
    "Warnings"); the closed loop (``curveguard.sim.closed_loop``) is why it exists."""
    limits: tuple[str, ...] = ("lane_left", "lane_right", "gg")
    """The soft limits whose violation makes a plan danger, of ``speed``, ``lane_left``,
    ``lane_right``, ``gg`` (``planning.ocp.SLACK_NAMES``)."""
    violation_tol: float = 1e-3
    """Excess over a limit above which it counts as broken (m/s, m, or g-g usage)."""
    policy: WarningPolicy = field(default_factory=WarningPolicy)
    """How the plans' levels become the shown warning: confirm, clear, refractory, minimum speed."""

    def __post_init__(self) -> None:
        for name, ok, want in (
            ("brake_floor_mps2", self.brake_floor_mps2 >= 0, ">= 0 m/s²"),
            ("hold_brake_mps2", self.hold_brake_mps2 >= 0, ">= 0 m/s² (inf: off)"),
            ("brake_window_s", self.brake_window_s > 0, "> 0 s"),
            ("act_within_s", self.act_within_s > 0, "> 0 s (inf: always warn)"),
            ("act_accel_for_s", self.act_accel_for_s >= 0, ">= 0 s"),
            ("act_brake_mps2", self.act_brake_mps2 > 0, "> 0 m/s² (inf: the grip speed itself)"),
            ("violation_tol", self.violation_tol >= 0, ">= 0"),
        ):
            if not ok:  # also refuses NaN
                raise InputError(f"warning.{name} must be {want}, not {getattr(self, name)!r}")
        if math.isfinite(self.act_brake_mps2) and self.act_accel_for_s not in (0.0, math.inf):
            raise InputError(
                "warning.act_accel_for_s must be 0 or inf with a finite act_brake_mps2, "
                f"not {self.act_accel_for_s!r}"
            )
        unknown = sorted(set(self.limits) - set(SLACK_NAMES))
        if unknown:
            raise InputError(
                f"warning.limits: unknown limit(s) {', '.join(unknown)}; known: {', '.join(SLACK_NAMES)}"
            )

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None, base: WarningConfig | None = None) -> WarningConfig:
        """From a flat mapping (``ride.toml``'s ``[warning]``, the command line), over ``base``:
        ``caution_mps3``, ``danger_mps3``, ``limits`` (a list of names), the policy's fields
        (``confirm_s``, ``clear_after_s``, ``refractory_s``, ``min_speed_kmh``), and this class's
        numeric fields; ``act_within_s = 0`` means always.

        >>> WarningConfig.from_dict({"danger_mps3": -0.8, "min_speed_kmh": 30}).thresholds.danger_mps3
        -0.8
        """
        base = base or cls()
        if not data:
            return base
        if not isinstance(data, dict):
            raise InputError(f"warning must be a table of named fields, got {type(data).__name__}")
        own = {f.name for f in fields(cls)} - {"thresholds", "policy", "limits"}
        policy = {f.name for f in fields(WarningPolicy)} - {"min_speed_mps"} | {"min_speed_kmh"}
        thresholds = {f.name for f in fields(WarningThresholds)}
        unknown = sorted(set(data) - own - policy - thresholds - {"limits"})
        if unknown:
            known = sorted(own | policy | thresholds | {"limits"})
            raise InputError(f"unknown warning field(s) {', '.join(unknown)}; known: {', '.join(known)}")
        values: dict[str, dict[str, Any]] = {"own": {}, "policy": {}, "thresholds": {}}
        for key, value in data.items():
            if key == "limits":
                if not (isinstance(value, list | tuple) and all(isinstance(v, str) for v in value)):
                    raise InputError(f"warning.limits must be a list of limit names, got {value!r}")
                values["own"]["limits"] = tuple(value)
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"warning.{key} must be a number, got {value!r}")
            v = float(value)
            if key == "act_within_s" and v == 0:
                v = math.inf
            if key == "min_speed_kmh":
                if not v >= 0:
                    raise InputError(f"warning.min_speed_kmh must be >= 0 km/h, not {v:g}")
                values["policy"]["min_speed_mps"] = v / 3.6
            else:
                values["own" if key in own else "policy" if key in policy else "thresholds"][key] = v
        return replace(
            base,
            **values["own"],
            thresholds=replace(base.thresholds, **values["thresholds"]),
            policy=replace(base.policy, **values["policy"]),
        )


@dataclass(frozen=True)
class PlanFacts:
    """What the rule reads of one plan: plain numbers, so that a benchmark can log them and decide
    again for another configuration (``min_accel_mps2`` and ``time_to_act_s`` depend on the
    configuration's ``brake_window_s``, ``act_accel_for_s`` and ``act_brake_mps2``)."""

    status: SolveStatus
    jerk_now_mps3: float
    """j_x*(0), m/s³."""
    violation: dict[str, float]
    """Largest excess over each soft limit along the plan (``PlanSolution.violations``)."""
    min_accel_mps2: float
    """The plan's lowest acceleration within the brake window ahead, m/s²."""
    time_to_act_s: float
    """The time left to act (:func:`time_to_act_s`), s."""


def plan_facts(sol: PlanSolution, config: WarningConfig) -> PlanFacts:
    """The facts of a plan, all from the plan itself: its start state's speed u and acceleration
    u̇ = a_x − g·grade(0) (DESIGN §3, a_x the forward specific force), its road and trajectory."""
    problem = sol.problem
    road, speed = problem.road, problem.state.speed
    u_dot = problem.state.accel - GRAVITY_MPS2 * float(road.grade[0])
    ahead = sol.s_m - sol.s_m[0] <= max(speed, 1.0) * config.brake_window_s
    t_act = time_to_act_s(road.s_m, road.curvature, speed, u_dot, problem.vehicle.ay_max, config)
    return PlanFacts(
        status=SolveStatus(sol.status),
        jerk_now_mps3=float(sol.jerk_now_mps3),
        violation=dict(sol.violations),
        min_accel_mps2=float(np.min(sol.state("accel")[ahead])),
        time_to_act_s=t_act,
    )


def time_to_act_s(
    s_m: np.ndarray,
    curvature: np.ndarray,
    speed_mps: float,
    u_dot_mps2: float,
    ay_max_mps2: float,
    config: WarningConfig,
) -> float:
    """The time the rider has left to act on the road ahead (stations ``s_m``, m; ``curvature``,
    1/m) at speed u (m/s) and acceleration u̇ (m/s²), s: with ``act_brake_mps2`` infinite, the time
    before keeping his speed (u̇ for ``act_accel_for_s``) would exceed a grip speed √(a_y,max/|κ|)
    (:func:`~curveguard.warning.kinematics.time_to_overspeed_s`); else the time he may go on as he
    is (u̇ where negative or ``act_accel_for_s`` is inf; else 0) before he must brake at
    ``act_brake_mps2`` (:func:`~curveguard.warning.kinematics.time_to_brake_s`).

    20 m/s, 100 m before an arc of radius 40 m (grip speed 16.7 m/s): 5 s before he is too fast,
    3.5 s before he must brake at 2 m/s²:

    >>> s = np.arange(0.0, 200.0, 2.0)
    >>> kappa = np.where(s >= 100.0, 1 / 40.0, 0.0)
    >>> [time_to_act_s(s, kappa, 20.0, 0.0, 7.0, WarningConfig(act_brake_mps2=b)) for b in (math.inf, 2.0)]
    [5.0, 3.5]
    """
    if not math.isfinite(config.act_brake_mps2):
        return float(
            time_to_overspeed_s(s_m, curvature, speed_mps, u_dot_mps2, ay_max_mps2, config.act_accel_for_s)
        )
    a0 = u_dot_mps2 if math.isfinite(u_dot_mps2) else 0.0
    if config.act_accel_for_s == 0.0:
        a0 = min(a0, 0.0)
    return float(time_to_brake_s(s_m, curvature, speed_mps, a0, ay_max_mps2, config.act_brake_mps2))


def plan_level(facts: PlanFacts, config: WarningConfig) -> Level | None:
    """The level of one plan by the rule of the module docstring; ``None`` where it was not judged.

    >>> f = PlanFacts(SolveStatus.OPTIMAL, -0.8, {"gg": 0.0}, -2.0, 4.0)
    >>> c = WarningConfig()
    >>> plan_level(f, c), plan_level(replace(f, time_to_act_s=9.0), c)
    (<Level.DANGER: 'danger'>, <Level.CAUTION: 'caution'>)
    >>> plan_level(replace(f, min_accel_mps2=0.3), c), plan_level(replace(f, status="iteration limit"), c)
    (<Level.SAFE: 'safe'>, None)
    >>> plan_level(replace(f, jerk_now_mps3=0.0, violation={"gg": 0.2}), c)
    <Level.DANGER: 'danger'>
    """
    status = SolveStatus(facts.status)
    if status.cut_short:
        return None
    if not status.solved:
        return Level.DANGER
    if any(facts.violation.get(k, 0.0) > config.violation_tol for k in config.limits):
        return Level.DANGER
    j, thr = facts.jerk_now_mps3, config.thresholds
    if not math.isfinite(j):
        return Level.DANGER
    if j >= thr.caution_mps3 or not facts.min_accel_mps2 < -config.brake_floor_mps2:
        return Level.SAFE
    if j > thr.danger_mps3 or facts.time_to_act_s > config.act_within_s:
        return Level.CAUTION
    return Level.DANGER


def holds_danger(facts: PlanFacts, config: WarningConfig) -> bool:
    """Whether a danger already shown is held at this plan (module docstring): a judged plan that
    still decelerates harder than ``hold_brake_mps2`` within the brake window.

    >>> f = PlanFacts(SolveStatus.OPTIMAL, 0.4, {}, -1.6, 9.0)
    >>> holds_danger(f, WarningConfig()), holds_danger(f, WarningConfig(hold_brake_mps2=math.inf))
    (True, False)
    """
    return SolveStatus(facts.status).solved and facts.min_accel_mps2 < -config.hold_brake_mps2


def assess(sol: PlanSolution, config: WarningConfig) -> Level | None:
    """:func:`plan_level` of :func:`plan_facts`: the level of a plan."""
    return plan_level(plan_facts(sol, config), config)


def overrides_from_text(items: list[str] | None) -> dict[str, Any]:
    """``KEY=VALUE`` pairs from the command line as a mapping for :meth:`WarningConfig.from_dict`:
    numbers, or for ``limits`` names joined by commas (empty: none).

    >>> overrides_from_text(["danger_mps3=-0.8", "limits=lane_left,gg"])
    {'danger_mps3': -0.8, 'limits': ['lane_left', 'gg']}
    """
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"--warning wants KEY=VALUE (e.g. danger_mps3=-0.8), got {item!r}")
        if key == "limits":
            out[key] = [t.strip() for t in text.split(",") if t.strip()]
            continue
        try:
            out[key] = float(text)
        except ValueError:
            raise InputError(f"--warning {key} wants a number, got {text!r}") from None
    return out
