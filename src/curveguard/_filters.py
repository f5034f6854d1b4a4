"""A first-order low-pass with its filtered rate, shared by the live path (lean, lane offset) and
perception's optional smoothing. Written here rather than with scipy.signal: it runs one sample
at a time on an uneven clock, which scipy's filters (fixed sample rates, whole arrays) do not."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class LowPass:
    """y ← y + (1 − e^(−Δt/τ))·(x − y); also the filtered rate of change."""

    tau_s: float
    value: float = math.nan
    rate: float = 0.0
    t: float = math.nan

    def __call__(self, x: float, t: float) -> float:
        if not math.isfinite(x):
            return self.value
        if not math.isfinite(self.value):
            self.value, self.t, self.rate = x, t, 0.0
            return x
        dt = max(t - self.t, 1e-6)
        gain = 1.0 - math.exp(-dt / self.tau_s) if self.tau_s > 0 else 1.0
        new = self.value + gain * (x - self.value)
        self.rate += (1.0 - math.exp(-dt / max(self.tau_s * 2, 1e-6))) * ((new - self.value) / dt - self.rate)
        self.value, self.t = new, t
        return new
