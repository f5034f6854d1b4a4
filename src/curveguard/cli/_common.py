"""What the commands share: the consoles, the warning settings' help, JSON without NaN."""

from __future__ import annotations

import math
from typing import Any

from rich.console import Console

from curveguard.errors import InputError

err = Console(stderr=True, markup=False, highlight=False, soft_wrap=True)
out = Console(markup=False)  # user paths may hold brackets

WARNING_HELP = (
    "A warning setting KEY=VALUE (repeatable): danger_mps3, caution_mps3, brake_floor_mps2, "
    "brake_window_s, act_within_s, act_accel_for_s, act_brake_mps2, hold_brake_mps2, confirm_s, "
    "clear_after_s, refractory_s, min_speed_kmh, limits=lane_left,lane_right,gg, … (DESIGN §5)."
)


def finite(obj: Any) -> Any:
    """JSON has no NaN: non-finite numbers become null."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [finite(v) for v in obj]
    return obj


def parse_shares(text: str) -> tuple[float, float, float]:
    """``--split``'s three shares of sequences in train, val, test.

    >>> parse_shares("0.75,0.05,0.2")
    (0.75, 0.05, 0.2)
    """
    try:
        shares = tuple(float(v) for v in text.split(","))
    except ValueError:
        shares = ()
    if len(shares) != 3:
        raise InputError(f"--split must be three numbers like 0.75,0.05,0.2, got {text!r}")
    return shares[0], shares[1], shares[2]
