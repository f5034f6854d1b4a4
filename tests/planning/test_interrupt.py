"""Ctrl-C during a solve stops the run: CasADi turns a KeyboardInterrupt raised while IPOPT runs
into a failed solve and returns, which would read as a danger and let the run go on."""

from __future__ import annotations

import contextlib
import signal
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from curveguard.planning import Planner
from curveguard.planning.solver import _interruptible


class SigintAtIteration(ca.Callback):
    """An IPOPT iteration callback that sends the process SIGINT at iteration ``at``: Ctrl-C in
    the middle of a solve, at a known point."""

    def __init__(self, nx: int, ng: int, at: int) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng, self.at, self.calls = nx, ng, at, 0
        self.construct("sigint_at_iteration", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        self.calls += 1
        if self.calls == self.at:
            signal.raise_signal(signal.SIGINT)
        return [0]


def test_ctrl_c_in_the_middle_of_an_ipopt_solve_raises_keyboard_interrupt(case80):
    problem = case80.problem
    options = Planner().options
    tr = Planner(options).transcription(problem.n_steps, problem.ds_m)
    callback = SigintAtIteration(tr.n_w, int(np.asarray(tr.lbg).size), at=3)
    planner = Planner(replace(options, extra={"iteration_callback": callback}))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            planner.solve(problem)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert callback.calls == 3  # stopped there, not run to the end
    assert signal.getsignal(signal.SIGINT) is previous


def test_a_swallowed_interrupt_is_raised_again_after_the_solve():
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        # the innermost swallows the interrupt, as CasADi does
        with pytest.raises(KeyboardInterrupt), _interruptible(), contextlib.suppress(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_an_interrupt_the_solver_turned_into_an_error_is_raised_again():
    """CasADi may report an interrupt raised inside an evaluation as a RuntimeError of its own: the
    interrupt still ends the run, it is not read as a failed solve."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt), _interruptible():
            try:
                signal.raise_signal(signal.SIGINT)
            except KeyboardInterrupt:
                raise RuntimeError(".../casadi/core/function_internal.hpp: KeyboardInterrupt") from None
    finally:
        signal.signal(signal.SIGINT, previous)
    assert signal.getsignal(signal.SIGINT) is previous


def test_an_ignored_sigint_stays_ignored():
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with _interruptible():
            signal.raise_signal(signal.SIGINT)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
