"""The optimal control problem of the paper (§III-D), declared apart from how it is solved.

:class:`PlanProblem` is *what* to solve: the road ahead on a uniform grid, the rider's start state,
the vehicle and the cost weights. :class:`Transcription` is *how*: the NLP of DESIGN §3 in CasADi,
built once for a horizon length N, a step ds and the :class:`PlannerOptions`, with every number that
changes from one solve to the next (road arrays, start state, vehicle, weights) a parameter.

Transcription (DESIGN §3): space domain, forward Euler ``x_{k+1} = x_k + ds·x'(x_k, v_k)``, multiple
shooting with every ``x_k`` and ``v_k`` a variable, ``x_0`` pinned to the start state by an equality.
Stage costs, each per metre (weighted by ds)::

    q_t (1 − n κ)/(u cos α)  +  q_a · gg  +  r_x j_x² + r_ψ j_ψ²  +  L1 penalties on slacks

summed over k = 0 … N−1 (plus the last stage's slacks). Path constraints at k = 1 … N are soft, an
exact L1 penalty on one slack per constraint family (Fletcher, *Practical Methods of Optimization*,
1987, §12.3: the L1 penalty is exact once its weight exceeds the constraint's multiplier): speed
limit; left and right lane limits (roll-dependent: ``max(0, −φ h_r) ≤ n ≤ min(b_r, b_r − φ h_r)``);
g-g ellipse ``gg ≤ 1``. The first stages after the start are fixed by the start state alone, so a
start over a limit still has a solution, and the size of the violation is reported. The terminal set
``n = b_r/2, α = 0, w_φ = 0, a_x = 0, a_ψ = 0, w_ψ = κ u/(1 − κ b_r/2)`` is hard, and so is the
model's domain (speed, heading, roll) from stage ``free_stages`` on; :func:`check_start_state`
refuses a start state that leaves that domain before the inputs can act.

Variables and constraints are ordered stage by stage (``x_k, v_k`` then ``x_{k+1}``; the dynamics
gap of stage k, then its path constraints), the layout FATROP and HPIPM need; IPOPT does not care.
The last stage holds the terminal set alone: its soft limits are imposed on the step that reaches it,
``x_{N−1} + ds·x'(x_{N−1}, v_{N−1})`` (equal to ``x_N`` once the gap closes, so the problem is the
same), with their slacks among stage N−1's controls, because HPIPM's interface takes no controls at
the last stage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from curveguard.errors import InputError, RoadProfileError, StartStateError
from curveguard.params import GRAVITY_MPS2, CostWeights, Vehicle
from curveguard.planning import model
from curveguard.planning.backends import backend
from curveguard.planning.backends.base import Mode
from curveguard.road.profile import RoadProfile

SLACK_NAMES = ("speed", "lane_left", "lane_right", "gg")
"""The soft constraint families, in the order of their slacks in each stage's controls."""
NV = model.NU + len(SLACK_NAMES)
"""Controls per stage: the two jerks, then one slack per soft constraint family."""
N_TERMINAL = 6


@dataclass(frozen=True)
class RiderState:
    """The rider's state at s = 0 in the road frame (DESIGN §2); field names as the scenario JSON."""

    n: float
    """Lateral offset of the contact point from the lane's left boundary, m, positive right."""
    heading: float = 0.0
    """Local heading α (vehicle minus road heading), rad, positive right (|α| < 0.5)."""
    roll: float = 0.0
    """Roll φ, rad, positive leaning right (|φ| < 1.2)."""
    speed: float = 20.0
    """Speed u, m/s (2 … 90)."""
    yaw_rate: float = 0.0
    """Yaw rate w_ψ, rad/s, positive turning right."""
    roll_rate: float = 0.0
    """Roll rate w_φ, rad/s."""
    accel: float = 0.0
    """Longitudinal acceleration a_x, m/s²."""
    yaw_accel: float = 0.0
    """Yaw acceleration a_ψ, rad/s²."""

    def as_array(self) -> np.ndarray:
        return np.array([getattr(self, name) for name in model.STATE_NAMES], dtype=np.float64)


@dataclass(frozen=True)
class PlannerOptions:
    """How the problem is transcribed and solved. Changing any of these builds a new NLP."""

    slope: bool = True
    """Model the road grade (off: the paper's ablation without slope)."""
    roll_lane_limits: bool = True
    """Lane limits depend on roll through the rider's head (off: plain 0 ≤ n ≤ b_r)."""
    solver: str = "ipopt"
    """NLP solver, by its backend's name (:func:`curveguard.planning.backends.names`): ``ipopt``
    (IPOPT with MUMPS), ``fatrop``, or ``rti`` (real-time iterations: SQP steps with HPIPM from the
    shifted previous plan, IPOPT for the first plan and whenever they have not converged); all
    ship in the CasADi wheel."""
    penalty_speed: float = 10.0
    """L1 weight of speed over the limit, per (m/s) per metre; far above the limit's multiplier."""
    penalty_lane: float = 1000.0
    """L1 weight of the contact point (or head) outside the lane, per m per metre."""
    penalty_gg: float = 1000.0
    """L1 weight of g-g usage over 1, per unit per metre (tyre grip is no softer than the law)."""
    jerk_x_max: float = math.inf
    """Bound on |j_x|, m/s³. None by default: the jerk cost keeps jerks small, and a bound can leave
    a noisy start state (a yaw rate the road does not explain) without any plan."""
    jerk_yaw_max: float = math.inf
    """Bound on |j_ψ|, rad/s³ (none by default, as for j_x)."""
    speed_min: float = 1.0
    """Lowest speed the space-domain model admits, m/s."""
    speed_max: float = 100.0
    """Highest speed the model admits, m/s."""
    heading_max: float = 1.0
    """Largest |α| the model admits, rad."""
    roll_max: float = 1.3
    """Largest |φ| the model admits, rad."""
    free_stages: int = 4
    """Stages after the start (k < free_stages) where these model-domain bounds are not imposed: the
    start state alone decides them."""
    max_iter: int = 1000
    """Iteration limit of the NLP solver."""
    tol: float = 1e-8
    """Convergence tolerance of the NLP solver."""
    warm_tol: float = 1e-6
    """Convergence tolerance of warm-started IPOPT re-solves (a receding-horizon loop): one iteration
    fewer; j_x*(0) stays within 5e-4 m/s³ of the tight optimum (tests/planning/test_planner.py)."""
    rti_steps: int = 1
    """SQP steps of each warm ``rti`` solve (≥ 1): one is the real-time iteration proper."""
    rti_tol: float = 1e-2
    """Residual bound of a warm ``rti`` solve (largest constraint violation and largest gradient of
    the Lagrangian, after its steps); above it the planner makes a full solve instead."""
    deadline_s: float = math.inf
    """Wall-clock bound on each solve, s (> 0; inf: none). Only a live loop sets one: a solve it cuts
    short ends with status ``deadline missed``, and how far IPOPT got by then depends on the
    machine's speed and load. Offline work is bounded by ``max_iter`` alone, so that it gives the
    same plans on any machine."""

    def __post_init__(self) -> None:
        if not (self.deadline_s > 0 and self.max_iter >= 1):  # also refuses NaN
            raise InputError(
                f"the planner needs a deadline > 0 s and max_iter >= 1, not {self.deadline_s!r}, "
                f"{self.max_iter!r}"
            )
        if not (self.rti_steps >= 1 and self.rti_tol > 0):
            raise InputError(
                f"real-time iterations need rti_steps >= 1 and rti_tol > 0, not {self.rti_steps!r}, "
                f"{self.rti_tol!r}"
            )
        backend(self.solver).check(self)

    extra: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)
    """Further options of the full solves (cold and warm), passed through as given (e.g.
    ``{"ipopt.mu_strategy": "adaptive"}``)."""


@dataclass(frozen=True)
class PlanProblem:
    """One planning problem: the road ahead (uniform grid from s = 0), start state, vehicle, weights."""

    road: RoadProfile
    state: RiderState
    vehicle: Vehicle = Vehicle()
    weights: CostWeights = CostWeights()

    def __post_init__(self) -> None:
        steps = np.diff(self.road.s_m)
        if not np.allclose(steps, steps[0], rtol=1e-9, atol=1e-9):
            raise RoadProfileError(
                "the planner needs the road on a uniform grid of steps ds; resample it first "
                "(RoadProfile.resample or .ahead)"
            )

    @property
    def ds_m(self) -> float:
        return float(self.road.s_m[1] - self.road.s_m[0])

    @property
    def n_steps(self) -> int:
        return self.road.n_samples - 1


def check_start_state(problem: PlanProblem, options: PlannerOptions) -> None:
    """Refuse, with a clear line, a start state outside the model's domain (not: over a limit)."""
    st = problem.state
    x0 = st.as_array()
    if not np.isfinite(x0).all():
        bad = [name for name, v in zip(model.STATE_NAMES, x0, strict=True) if not math.isfinite(v)]
        raise StartStateError(f"start state has non-finite {', '.join(bad)}")
    if not 2.0 <= st.speed <= options.speed_max:
        raise StartStateError(
            f"start speed {st.speed:.2f} m/s is outside 2 … {options.speed_max:g} m/s, where the "
            "space-domain model holds (below walking pace there is nothing to plan)"
        )
    if abs(st.heading) > 0.5:
        raise StartStateError(f"start heading {st.heading:.3f} rad is not along the road (|α| ≤ 0.5 rad)")
    if abs(st.roll) > 1.2:
        raise StartStateError(f"start roll {st.roll:.3f} rad is beyond a motorcycle's lean (|φ| ≤ 1.2 rad)")
    road = problem.road
    if abs(1 - st.n * road.curvature[0]) < 0.1 or (st.n * road.curvature[0]) > 0.9:
        raise StartStateError(f"start offset n = {st.n:.2f} m is at the centre of the road's curvature")
    # the first stages are fixed by the start state (the jerks act only through the accelerations):
    # follow them with zero jerk and refuse a start that leaves the model's domain before the
    # domain bounds begin (a bike that stops, turns across the road or falls over)
    veh = model.vehicle_vector(problem.vehicle)
    x = x0
    for k in range(min(max(1, options.free_stages), problem.n_steps)):
        grade = road.grade[k] if options.slope else 0.0
        x = model.euler_step(x, np.zeros(model.NU), road.curvature[k], grade, veh, problem.ds_m)
        where = f"within {(k + 1) * problem.ds_m:g} m of the start"
        if not np.isfinite(x).all() or x[3] < options.speed_min:
            raise StartStateError(
                f"start state (speed {st.speed:.2f} m/s, accel {st.accel:.2f} m/s²) stops the bike {where}"
            )
        if abs(x[1]) > options.heading_max or abs(x[2]) > options.roll_max:
            raise StartStateError(
                f"start state (roll {st.roll:.2f} rad, roll rate {st.roll_rate:.2f} rad/s, heading "
                f"{st.heading:.2f} rad, yaw rate {st.yaw_rate:.2f} rad/s) leaves the model's domain {where}"
            )


def limit_excess(problem: PlanProblem, states: np.ndarray, options: PlannerOptions) -> dict[str, np.ndarray]:
    """How far each stage of a trajectory breaks each soft limit (0 where it keeps it), per
    :data:`SLACK_NAMES`: speed over the limit (m/s), contact point or head beyond the lane's left
    and right edges (m), g-g usage over 1. Stage 0 is the start state itself."""
    road, veh = problem.road, problem.vehicle
    n, alpha, phi, u, w_psi, a_x = (states[:, i] for i in (0, 1, 2, 3, 4, 6))
    grade = road.grade if options.slope else np.zeros_like(road.grade)
    head = phi * veh.rider_height if options.roll_lane_limits else np.zeros_like(phi)
    gg = ((a_x - GRAVITY_MPS2 * grade * np.cos(alpha)) / veh.ax_max) ** 2 + (u * w_psi / veh.ay_max) ** 2
    excess = {
        "speed": u - road.speed_limit_mps,
        "lane_left": np.maximum(-n, -n - head),
        "lane_right": np.maximum(n - road.width_m, n + head - road.width_m),
        "gg": gg - 1.0,
    }
    return {name: np.maximum(value, 0.0) for name, value in excess.items()}


class Transcription:
    """The NLP of DESIGN §3 for N steps of ds metres, built once (CasADi SX, exact Hessian)."""

    def __init__(self, n_steps: int, ds_m: float, options: PlannerOptions) -> None:
        if n_steps < 10:
            raise RoadProfileError(f"a planning horizon needs at least 10 steps, got {n_steps}")
        self.N, self.ds, self.options = n_steps, float(ds_m), options
        N, ds, o = self.N, self.ds, options
        g = GRAVITY_MPS2
        nx, nv = model.NX, NV

        # parameters: road (4 × (N+1)), start state, vehicle, weights
        n_veh = len(model.VEHICLE_FIELDS)
        P = ca.SX.sym("p", 4 * (N + 1) + nx + n_veh + 4)
        kap, grd, wid, vlim = (P[i * (N + 1) : (i + 1) * (N + 1)].T for i in range(4))
        off = 4 * (N + 1)
        x_init = P[off : off + nx]
        veh = P[off + nx : off + nx + n_veh]
        wts = P[off + nx + n_veh :]
        if not o.slope:
            grd = ca.SX.zeros(1, N + 1)

        # one stage, symbolically; mapped over the horizon below
        x, v = ca.SX.sym("x", nx), ca.SX.sym("v", nv)
        k_, g_, b_, vl_ = (ca.SX.sym(name) for name in ("kappa", "grade", "width", "vlim"))
        vh, wt = ca.SX.sym("veh", n_veh), ca.SX.sym("w", 4)
        slack = v[model.NU :]
        gg = model.gg_usage(x, g_, vh, g)
        rows = [x[3] - vl_ - slack[0], -x[0] - slack[1]]
        if o.roll_lane_limits:
            rows.append(-x[0] - x[2] * vh[6] - slack[1])
        rows.append(x[0] - b_ - slack[2])
        if o.roll_lane_limits:
            rows.append(x[0] + x[2] * vh[6] - b_ - slack[2])
        rows.append(gg - 1 - slack[3])
        n_path = len(rows)
        path_f = ca.Function("path", [x, v, k_, g_, b_, vl_, vh], [ca.vertcat(*rows)])
        step_f = ca.Function("step", [x, v, k_, g_, vh], [x + ds * model.space_dynamics(x, v, k_, g_, vh, g)])
        stage_cost = ds * (
            wt[0] * (1 - x[0] * k_) / (x[3] * ca.cos(x[1]))
            + wt[1] * gg
            + wt[2] * v[0] ** 2
            + wt[3] * v[1] ** 2
            + o.penalty_speed * slack[0]
            + o.penalty_lane * (slack[1] + slack[2])
            + o.penalty_gg * slack[3]
        )
        cost_f = ca.Function("cost", [x, v, k_, g_, vh, wt], [stage_cost])

        # variables, stage by stage: x_0, v_0, x_1, v_1, …, x_{N−1}, v_{N−1}, the slacks of the last
        # stage's limits, x_N (those slacks are stage N−1's: the last stage holds no controls)
        stage = nx + nv
        n_slack = len(SLACK_NAMES)
        self.n_w = N * stage + n_slack + nx
        W = ca.SX.sym("w", self.n_w)
        M = ca.reshape(W[: N * stage], stage, N)
        slack_N = W[N * stage : N * stage + n_slack]
        X = ca.horzcat(M[:nx, :], W[N * stage + n_slack :])
        V = M[nx:, :]
        veh_N = ca.repmat(veh, 1, N)
        gaps = X[:, 1:] - step_f.map(N)(X[:, :N], V, kap[:N], grd[:N], veh_N)
        paths = path_f.map(N - 1)(X[:, 1:N], V[:, 1:], kap[1:N], grd[1:N], wid[1:N], vlim[1:N], veh_N[:, 1:])
        # the last stage's limits, on the step into it (x_N once the gap closes): a constraint of
        # stage N−1, so that stage N holds the terminal set alone
        x_last = step_f(X[:, N - 1], V[:, N - 1], kap[N - 1], grd[N - 1], veh)
        path_N = path_f(
            x_last, ca.vertcat(ca.SX.zeros(model.NU), slack_N), kap[N], grd[N], wid[N], vlim[N], veh
        )
        J = ca.sum2(cost_f.map(N)(X[:, :N], V, kap[:N], grd[:N], veh_N, ca.repmat(wts, 1, N)))
        J += ds * (
            o.penalty_speed * slack_N[0]
            + o.penalty_lane * (slack_N[1] + slack_N[2])
            + o.penalty_gg * slack_N[3]
        )
        half = wid[N] / 2
        xN = X[:, N]
        terminal = ca.vertcat(
            xN[0] - half, xN[1], xN[5], xN[6], xN[7], xN[4] * (1 - kap[N] * half) - kap[N] * xN[3]
        )
        # constraints, stage by stage as FATROP reads them: per stage k the gap x_{k+1} − (x_k + ds·x'_k),
        # then the path constraints of stage k (at k = 0: x_0 = start); last stage: path, terminal set
        G = ca.vertcat(gaps[:, 0], X[:, 0] - x_init, ca.vec(ca.vertcat(gaps[:, 1:], paths)), path_N, terminal)

        block = nx + n_path
        base = 2 * nx
        self.n_path = n_path
        self.gi_gap = np.vstack([np.arange(nx), base + block * np.arange(N - 1)[:, None] + np.arange(nx)])
        self.gi_path = np.vstack([
            base + block * np.arange(N - 1)[:, None] + nx + np.arange(n_path),
            base + block * (N - 1) + np.arange(n_path),
        ])  # fmt: skip
        n_g = int(G.numel())
        self.lbg, self.ubg = np.zeros(n_g), np.zeros(n_g)
        self.lbg[self.gi_path] = -np.inf
        starts = [k * stage for k in range(N)] + [N * stage + n_slack]
        self.wi_x = np.array([np.arange(nx) + start for start in starts])
        self.wi_v = np.array([np.arange(nv) + k * stage + nx for k in range(N)])
        self.wi_slack_N = N * stage + np.arange(n_slack)
        self.lbw, self.ubw = self._variable_bounds()
        self.stages = {
            "N": N,
            "nx": [nx] * (N + 1),
            "nu": [nv] * (N - 1) + [nv + n_slack, 0],
            "ng": [nx] + [n_path] * (N - 2) + [2 * n_path, N_TERMINAL],
        }
        """The stage structure of variables and constraints, as structure-exploiting solvers read it
        (per stage: states, controls, and the constraints besides the gap)."""
        self.nlp = {"x": W, "p": P, "f": J, "g": G}
        self._solvers: dict[str, ca.Function] = {}

    def _variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        o, N = self.options, self.N
        lbw, ubw = np.full(self.n_w, -np.inf), np.full(self.n_w, np.inf)
        domain = {1: o.heading_max, 2: o.roll_max}
        for k in range(max(1, o.free_stages), N + 1):
            for i, lim in domain.items():
                lbw[self.wi_x[k, i]], ubw[self.wi_x[k, i]] = -lim, lim
            lbw[self.wi_x[k, 3]], ubw[self.wi_x[k, 3]] = o.speed_min, o.speed_max
        lbw[self.wi_v[:, 0]], ubw[self.wi_v[:, 0]] = -o.jerk_x_max, o.jerk_x_max
        lbw[self.wi_v[:, 1]], ubw[self.wi_v[:, 1]] = -o.jerk_yaw_max, o.jerk_yaw_max
        lbw[self.wi_v[:, model.NU :]] = 0.0
        lbw[self.wi_slack_N] = 0.0
        # stage 0 has no path constraints: its slacks only cost, and the optimum holds them at 0 (no
        # upper bound: a box with equal ends would leave an interior-point QP solver no interior)
        return lbw, ubw

    def parameters(self, problem: PlanProblem) -> np.ndarray:
        """The parameter vector of ``problem`` (whose grid must match this transcription)."""
        r = problem.road
        wts = problem.weights
        return np.concatenate([
            r.curvature, r.grade, r.width_m, r.speed_limit_mps, problem.state.as_array(),
            model.vehicle_vector(problem.vehicle), [wts.time, wts.accel, wts.jerk_x, wts.jerk_yaw],
        ])  # fmt: skip

    def solver(self, mode: Mode) -> ca.Function:
        """The CasADi NLP solver for a solve of this :data:`~curveguard.planning.backends.base.Mode`
        (built on first use; IPOPT keeps a second one tuned for warm starts)."""
        if mode == "warm" and not backend(self.options.solver).warm_duals:
            mode = "cold"  # one solver: a primal warm start needs no options of its own
        if mode not in self._solvers:
            self._solvers[mode] = self._make_solver(mode)
        return self._solvers[mode]

    def _make_solver(self, mode: Mode) -> ca.Function:
        chosen = backend(self.options.solver)
        opts = chosen.nlp_options(self, mode)
        if mode != "step":  # the extra options are the full solver's
            opts.update(self.options.extra)
        return ca.nlpsol("curveguard_ocp", chosen.plugin(mode), self.nlp, opts)
