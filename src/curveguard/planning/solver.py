"""Solve the planning problem: build once per grid and options, solve many, warm-start.

:class:`Planner` keeps one :class:`~curveguard.planning.ocp.Transcription` per (N, ds) and reuses
it, so a receding-horizon loop only pays CasADi's build once. A :class:`PlanSolution` carries the
optimal trajectory, its warning level and everything needed to warm-start the next solve: the primal
and dual solution, shifted along the road by the distance travelled since (linear interpolation
between stages, the end held).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from curveguard.errors import SolverError
from curveguard.params import GRAVITY_MPS2
from curveguard.planning import model
from curveguard.planning.backends import backend
from curveguard.planning.backends.base import Mode
from curveguard.planning.ocp import (
    PlannerOptions,
    PlanProblem,
    Transcription,
    check_start_state,
    limit_excess,
)
from curveguard.planning.status import SolveStatus


@dataclass(frozen=True, eq=False)
class PlanSolution:
    """The result of one solve. Arrays are over stations ``s_m`` (inputs over the first N)."""

    status: SolveStatus
    """How the solve ended, whatever the solver (:mod:`curveguard.planning.status`); the plan's
    warning level is :func:`curveguard.warning.assess`'s."""
    objective: float
    jerk_now_mps3: float
    """j_x*(0), the optimal longitudinal jerk at the rider's position, m/s³."""
    s_m: np.ndarray
    states: np.ndarray
    """(N+1, 8) states in :data:`~curveguard.planning.model.STATE_NAMES` order."""
    inputs: np.ndarray
    """(N, 2) jerks ``[j_x, j_ψ]``."""
    slacks: np.ndarray
    """(N+1, 4) slacks of the soft limits (none at stage 0), in ``ocp.SLACK_NAMES`` order."""
    travel_time_s: float
    solve_time_s: float
    iterations: int
    problem: PlanProblem = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)

    solver_status: str = ""
    """The solver's own word for how it stopped (IPOPT's return status), for diagnostics."""

    @property
    def solved(self) -> bool:
        return self.status.solved

    violations: dict[str, float] = field(default_factory=dict)
    """Largest excess over each soft limit along the plan, start state included (m/s, m, m, g-g
    usage over 1); 0 where the plan keeps the limit."""

    @property
    def jerk_min_mps3(self) -> float:
        return float(self.inputs[:, 0].min())

    def state(self, name: str) -> np.ndarray:
        return self.states[:, model.STATE_NAMES.index(name)]

    def trajectory(self) -> dict[str, list[float]]:
        """Arrays by state and input name plus ``s`` (inputs hold N values, at s[0 … N−1])."""
        out = {"s": self.s_m.tolist()}
        for i, name in enumerate(model.STATE_NAMES):
            out[name] = self.states[:, i].tolist()
        for i, name in enumerate(model.INPUT_NAMES):
            out[name] = self.inputs[:, i].tolist()
        return out


def _shift_rows(a: np.ndarray, steps: float) -> np.ndarray:
    """Rows of ``a`` moved forward by a (fractional) number of ``steps``, the last row held."""
    n = a.shape[0]
    pos = np.clip(np.arange(n) + steps, 0, n - 1)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, n - 1)
    frac = (pos - lo)[:, None]
    return (1 - frac) * a[lo] + frac * a[hi]


class Planner:
    """Builds the NLP once per horizon and step and solves it many times.

    >>> planner = Planner()
    >>> planner.options.solver
    'ipopt'
    """

    def __init__(self, options: PlannerOptions = PlannerOptions()) -> None:
        self.options = options
        self._cache: dict[tuple[int, float], Transcription] = {}

    def transcription(self, n_steps: int, ds_m: float) -> Transcription:
        key = (n_steps, round(ds_m, 9))
        if key not in self._cache:
            self._cache[key] = Transcription(n_steps, ds_m, self.options)
        return self._cache[key]

    def build(self, n_steps: int, ds_m: float, mode: Mode = "cold") -> float:
        """Build (if not yet built) the solver for this grid and mode; return the seconds it took."""
        t0 = time.perf_counter()
        self.transcription(n_steps, ds_m).solver(mode)
        return time.perf_counter() - t0

    def initial_guess(self, problem: PlanProblem, tr: Transcription) -> np.ndarray:
        """A cold start from the road alone: lane centre, steady lean, and a speed profile that
        every curve allows, reached from the start speed with half the braking and acceleration
        the g-g ellipse gives (a forward-backward pass, as in lap-time simulation)."""
        road, st, veh = problem.road, problem.state, problem.vehicle
        kap, ds = road.curvature, problem.ds_m
        u_curve = np.sqrt(0.8 * veh.ay_max / np.maximum(np.abs(kap), 1e-6))
        u = np.minimum(road.speed_limit_mps, u_curve)
        a = 0.5 * veh.ax_max
        for k in range(u.size - 2, -1, -1):  # backward: brake in time for what follows
            u[k] = min(u[k], np.sqrt(u[k + 1] ** 2 + 2 * a * ds))
        u[0] = st.speed
        for k in range(u.size - 1):  # forward: from the start speed, at most a_x,max/2 either way
            lo = np.sqrt(max(u[k] ** 2 - 2 * a * ds, 0.0))
            u[k + 1] = np.clip(u[k + 1], lo, np.sqrt(u[k] ** 2 + 2 * a * ds))
        u = np.maximum(u, tr.options.speed_min + 1.0)
        w = np.zeros(tr.n_w)
        xs = np.zeros((tr.N + 1, model.NX))
        xs[:, 0] = road.width_m / 2
        xs[:, 3] = u
        xs[:, 4] = u * kap / (1 - kap * road.width_m / 2)
        xs[:, 2] = np.arctan(u * xs[:, 4] / GRAVITY_MPS2)
        xs[:-1, 6] = np.diff(u**2) / (2 * ds)
        xs[0] = st.as_array()
        w[tr.wi_x] = xs
        return w

    def solve(
        self, problem: PlanProblem, warm_start: PlanSolution | None = None, shift_m: float = 0.0
    ) -> PlanSolution:
        """Solve ``problem``; with ``warm_start``, start from that solution moved ``shift_m`` metres
        ahead (primal and dual). A solve that does not converge is returned as a solution with its
        :class:`~curveguard.planning.status.SolveStatus`, not raised. A backend that
        :attr:`~curveguard.planning.backends.base.SolverBackend.steps` (``rti``) first takes its
        real-time iteration steps from the warm start, and makes a full solve only where they have
        not converged: from the shifted plan's primal alone, with a cold start's options (barrier,
        bound push, tolerance; the
        residual says the shifted plan is far from the optimum, and its duals with a small barrier
        then mislead the interior point); the solution counts the time and iterations of both."""
        check_start_state(problem, self.options)
        tr = self.transcription(problem.n_steps, problem.ds_m)
        bounds = {"p": tr.parameters(problem), "lbx": tr.lbw, "ubx": tr.ubw, "lbg": tr.lbg, "ubg": tr.ubg}
        # only a solved plan on the same grid is worth starting from (FATROP takes only its primal)
        if warm_start is None or not warm_start.solved or warm_start.w.size != tr.n_w:
            return self._run(problem, tr, {**bounds, "x0": self.initial_guess(problem, tr)}, "cold")
        args = {**bounds, **self._shifted(warm_start, tr, shift_m / problem.ds_m, problem)}
        if not backend(self.options.solver).steps:
            return self._run(problem, tr, args, "warm")
        step = self._run(problem, tr, args, "step")
        if step.solved:
            return step
        sol = self._run(problem, tr, {**bounds, "x0": args["x0"]}, "cold")
        return dataclasses.replace(
            sol,
            solve_time_s=step.solve_time_s + sol.solve_time_s,
            iterations=step.iterations + sol.iterations,
            solver_status=f"{step.solver_status}, then a full solve: {sol.solver_status}",
        )

    def _run(self, problem: PlanProblem, tr: Transcription, args: dict[str, Any], mode: Mode) -> PlanSolution:
        solver = tr.solver(mode)
        t0 = time.perf_counter()
        try:
            with _native_stdout_to_stderr(backend(self.options.solver).native_stdout), _interruptible():
                res = solver(**args)
        except RuntimeError as exc:  # CasADi raises on evaluation errors (NaN in the model, …)
            raise SolverError(f"the NLP solver stopped with an error: {_last_line(exc)}") from None
        solve_time = time.perf_counter() - t0
        return self._solution(problem, tr, res, solver.stats(), solve_time, mode)

    def _shifted(
        self, prev: PlanSolution, tr: Transcription, steps: float, problem: PlanProblem
    ) -> dict[str, Any]:
        w = np.asarray(prev.w)
        x = _shift_rows(w[tr.wi_x], steps)
        v = _shift_rows(w[tr.wi_v], steps)
        x[0] = problem.state.as_array()
        w_new = w.copy()  # the last stage's slacks stay as they were
        w_new[tr.wi_x], w_new[tr.wi_v] = x, v
        w_new[tr.wi_v[0, model.NU :]] = 0.0
        lx = np.asarray(prev.lam_x)
        lx_new = lx.copy()
        lx_new[tr.wi_x] = _shift_rows(lx[tr.wi_x], steps)
        lx_new[tr.wi_v] = _shift_rows(lx[tr.wi_v], steps)
        lg = np.asarray(prev.lam_g)
        lg_new = lg.copy()
        lg_new[tr.gi_path] = _shift_rows(lg[tr.gi_path], steps)
        lg_new[tr.gi_gap] = _shift_rows(lg[tr.gi_gap], steps)
        return {"x0": w_new, "lam_x0": lx_new, "lam_g0": lg_new}

    def _solution(
        self,
        problem: PlanProblem,
        tr: Transcription,
        res: dict[str, ca.DM],
        stats: dict[str, Any],
        solve_time: float,
        mode: Mode = "cold",
    ) -> PlanSolution:
        w = np.asarray(res["x"]).ravel()
        xs, vs = w[tr.wi_x], w[tr.wi_v]
        status = backend(self.options.solver).status(stats, mode)
        kap = problem.road.curvature[:-1]
        dt = problem.ds_m * (1 - xs[:-1, 0] * kap) / (xs[:-1, 3] * np.cos(xs[:-1, 1]))
        slacks = np.vstack([vs[:, model.NU :], w[tr.wi_slack_N]])
        excess = limit_excess(problem, xs, self.options)
        violations = {name: float(e.max()) for name, e in excess.items()}
        return PlanSolution(
            status=status,
            objective=float(res["f"]),
            jerk_now_mps3=float(vs[0, 0]),
            s_m=np.asarray(problem.road.s_m),
            states=xs,
            inputs=vs[:, : model.NU],
            slacks=slacks,
            travel_time_s=float(dt.sum()),
            solve_time_s=solve_time,
            iterations=int(stats.get("iter_count", -1)),
            problem=problem,
            lam_x=np.asarray(res["lam_x"]).ravel(),
            lam_g=np.asarray(res["lam_g"]).ravel(),
            w=w,
            violations=violations,
            solver_status=str(stats.get("return_status", "")),
        )


def _last_line(exc: Exception) -> str:
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    return lines[-1] if lines else type(exc).__name__


_HELD_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def _interruptible() -> Iterator[None]:
    """Pass SIGINT and SIGTERM through a solve. CasADi turns a Python exception raised while IPOPT
    runs (Ctrl-C's KeyboardInterrupt) into a failed solve and returns: without this, an interrupt
    would read as a plan that found no optimum (a danger) and the run would go on. Here a signal
    during the solve is noted (and still stops IPOPT at its next check); once the solver returns,
    the signal is raised again under the handlers that were in place, whatever the solver made of
    it (a failed solve, or an error of its own in place of the interrupt). A signal that was ignored
    stays ignored; outside the main thread, where Python delivers no signals, it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []

    def note(signum: int, _frame: object) -> None:
        caught.append(signum)
        raise KeyboardInterrupt  # stops IPOPT at its next check of the interpreter

    watched = [sig for sig in _HELD_SIGNALS if signal.getsignal(sig) is not signal.SIG_IGN]
    previous = {sig: signal.signal(sig, note) for sig in watched}
    try:
        yield
    except KeyboardInterrupt:
        if not caught:
            raise
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        # under the previous handler (KeyboardInterrupt, exit, …), also where the solver turned the
        # interrupt into an error of its own (CasADi's RuntimeError), which it then replaces
        for signum in dict.fromkeys(caught):
            signal.raise_signal(signum)


@contextlib.contextmanager
def _native_stdout_to_stderr(active: bool) -> Iterator[None]:
    """Send what native code prints to stdout (FATROP's banner) to stderr, so that stdout stays
    clean for ``--json`` output."""
    if not active:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
