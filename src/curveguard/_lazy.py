"""Re-exports that import their module on first use (PEP 562), for packages whose modules pull in
heavy libraries (torch, matplotlib, PyAV): ``curveguard.perception.Perception`` is there to import,
while ``import curveguard.perception.camera`` does not load torch."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_exports(package: str, where: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package`` exporting each name of ``where`` from its
    module (a name relative to the package)."""

    def getattr_(name: str) -> Any:
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{where[name]}"), name)

    def dir_() -> list[str]:
        return sorted(where)

    return getattr_, dir_
