"""The solver backends, by name: the planner, the live path and the command line reach a solver only
through :func:`backend` (see :mod:`.base` for what one owns).

>>> names()
('ipopt', 'fatrop', 'rti')
>>> backend("ipopt").warm_duals, backend("fatrop").warm_duals, backend("rti").plugin("step")
(True, False, 'sqpmethod')
"""

from __future__ import annotations

from curveguard.errors import InputError
from curveguard.planning.backends.base import SolverBackend
from curveguard.planning.backends.fatrop import FATROP
from curveguard.planning.backends.ipopt import IPOPT
from curveguard.planning.backends.rti import RTI

__all__ = ["SolverBackend", "backend", "names"]

_REGISTRY: dict[str, SolverBackend] = {b.name: b for b in (IPOPT, FATROP, RTI)}


def names() -> tuple[str, ...]:
    """The solvers one may choose, the default first."""
    return tuple(_REGISTRY)


def backend(name: str) -> SolverBackend:
    """The backend called ``name``; an :class:`~curveguard.errors.InputError` naming the choices
    for any other."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise InputError(f"unknown solver {name!r}; choose one of {', '.join(names())}") from None
