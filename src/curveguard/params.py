"""Parameters as frozen dataclasses, with units and ranges in their field docs.

Defaults are those of DESIGN §3: a sport-tourer with its rider, the paper's cost weights and its
warning thresholds. Every function that needs parameters takes them explicitly; there are no globals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Self

from curveguard.errors import InputError

#: Standard gravity, m/s².
GRAVITY_MPS2 = 9.81


def _check_positive(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise InputError(f"{type(obj).__name__}.{name} must be a positive finite number, got {value!r}")


def _check_nonnegative(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
            raise InputError(f"{type(obj).__name__}.{name} must be a finite number >= 0, got {value!r}")


class _FromDict:
    """Build a dataclass from a partial mapping: named fields override the defaults."""

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> Self:
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise InputError(f"{cls.__name__} must be an object of named fields, got {type(data).__name__}")
        known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(data) - known)
        if unknown:
            raise InputError(
                f"unknown {cls.__name__} field(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
            )
        values: dict[str, Any] = {}
        for key, value in data.items():
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"{cls.__name__}.{key} must be a number, got {value!r}")
            values[key] = float(value)
        return cls(**values)

    def to_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class Vehicle(_FromDict):
    """Motorcycle with rider (DESIGN §3). Field names are those of the scenario JSON. The camera's
    height h_c is the camera's (:attr:`Camera.height_m`)."""

    mass: float = 270.0
    """Total mass m of bike and rider, kg (100 … 600)."""
    cog_height: float = 0.64
    """Height h of the centre of gravity above the ground, m (0.3 … 1.2)."""
    roll_radius: float = 0.36
    """Radius of gyration ρ_x about the roll axis, m (0.1 … 1.0)."""
    wheel_radius: float = 0.30
    """Wheel radius R, m (0.2 … 0.45)."""
    tyre_radius: float = 0.07
    """Tyre cross-section radius r, m (0 … 0.15)."""
    wheel_inertia: float = 1.4
    """Spin inertia I_w of the wheels, kg·m² (0 … 5)."""
    rider_height: float = 1.5
    """Height h_r of the rider's head above the ground, m (0.8 … 2.0); sets the roll-dependent lane limits."""
    ax_max: float = 4.0
    """Largest longitudinal acceleration a_x,max of the g-g ellipse, m/s² (0.5 … 12)."""
    ay_max: float = 7.0
    """Largest lateral acceleration a_y,max of the g-g ellipse, m/s² (0.5 … 12)."""

    def __post_init__(self) -> None:
        _check_positive(
            self, ("mass", "cog_height", "roll_radius", "wheel_radius", "rider_height", "ax_max", "ay_max")
        )
        _check_nonnegative(self, ("tyre_radius", "wheel_inertia"))


@dataclass(frozen=True)
class CostWeights(_FromDict):
    """Weights of the planner's cost, each applied per metre of road (DESIGN §3)."""

    time: float = 1.0
    """q_t, weight of travel time, 1/m (cost per second of travel per metre of step) (>= 0)."""
    accel: float = 0.1
    """q_a, weight of the g-g usage (dimensionless ellipse value), per metre (>= 0)."""
    jerk_x: float = 0.1
    """r_x, weight of the squared longitudinal jerk, s⁶/m³ per metre (>= 0)."""
    jerk_yaw: float = 1.0
    """r_ψ, weight of the squared yaw jerk, s⁶ per metre (>= 0)."""

    def __post_init__(self) -> None:
        _check_nonnegative(self, ("time", "accel", "jerk_x", "jerk_yaw"))


@dataclass(frozen=True)
class WarningThresholds:
    """Thresholds on the optimal longitudinal jerk now, j_x*(0) (DESIGN §3)."""

    caution_mps3: float = -0.1
    """At or above this j_x*(0) (m/s³, <= 0) the plan is safe; below it, caution."""
    danger_mps3: float = -0.5
    """At or below this j_x*(0) (m/s³, < caution_mps3) the plan is danger."""

    def __post_init__(self) -> None:
        for name in ("caution_mps3", "danger_mps3"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value <= 0):
                raise InputError(f"WarningThresholds.{name} must be a finite number <= 0, got {value!r}")
        if not self.danger_mps3 < self.caution_mps3:
            raise InputError(
                f"the danger threshold ({self.danger_mps3} m/s³) must be below the caution threshold "
                f"({self.caution_mps3} m/s³)"
            )


@dataclass(frozen=True)
class Camera:
    """A forward camera: pinhole intrinsics with optional radial distortion, and its mount.

    Image axes: u to the right, v down, pixel centres at integer + 0.5. The mount gives the optical
    axis's pitch below the bike's longitudinal axis; roll follows the bike (DESIGN §2).
    """

    width_px: int = 320
    """Image width, pixels (16 … 8192)."""
    height_px: int = 180
    """Image height, pixels (16 … 8192)."""
    hfov_rad: float = math.radians(100.0)
    """Horizontal field of view of the image, edge to edge, rad (0.3 … 2.6, i.e. 17° … 149°)."""
    distortion: float = 0.0
    """λ of the one-parameter division model of radial distortion, x_u = x_d / (1 + λ·r_d²) on
    normalised coordinates (Fitzgibbon 2001), −0.6 … 0.3; negative is barrel distortion, as in action
    cameras; 0 is a pinhole."""
    height_m: float = 1.1
    """Height h_c of the camera above the ground with the bike upright, m (0.3 … 3.0): the one camera
    height, that of the contact point n(0) = b_r/2 + offset − h_c·sin φ (DESIGN §2)."""
    pitch_rad: float = math.radians(4.0)
    """Downward pitch of the optical axis, rad (−0.3 … 0.6)."""

    def __post_init__(self) -> None:
        for name in ("width_px", "height_px"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or value != int(value):
                raise InputError(f"Camera.{name} must be a whole number of pixels, got {value!r}")
            if not 16 <= value <= 8192:
                raise InputError(f"Camera.{name} must be within 16 … 8192 pixels, got {value!r}")
            object.__setattr__(self, name, int(value))
        _check_positive(self, ("hfov_rad", "height_m"))
        if not 0.3 <= self.hfov_rad <= 2.6:
            raise InputError(f"Camera.hfov_rad must be within 0.3 … 2.6 rad, got {self.hfov_rad!r}")
        for name, lo, hi in (("distortion", -0.6, 0.3), ("pitch_rad", -0.3, 0.6)):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and lo <= value <= hi):
                raise InputError(f"Camera.{name} must be within {lo} … {hi}, got {value!r}")
        f = self.focal_px
        corner2 = ((self.width_px / 2) ** 2 + (self.height_px / 2) ** 2) / f**2
        if not (math.isfinite(f) and 1 + self.distortion * corner2 > 0.05):
            raise InputError(
                f"Camera.distortion {self.distortion} is too strong for a {math.degrees(self.hfov_rad):.0f}° "
                "field of view (the image edges would see past 90°)"
            )

    @property
    def focal_px(self) -> float:
        """Focal length in pixels such that the image's side edges see ±hfov/2: with a = W/2 and
        t = tan(hfov/2), f = a·(1 + √(1 − 4λt²)) / (2t) (f = a/t for a pinhole)."""
        a, t = 0.5 * self.width_px, math.tan(0.5 * self.hfov_rad)
        disc = 1 - 4 * self.distortion * t * t
        return a * (1 + math.sqrt(disc)) / (2 * t) if disc >= 0 else math.nan

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> Camera:
        """From a config mapping (ride.toml's ``[camera]``): ``width_px``, ``height_px``, ``hfov_deg``,
        ``distortion``, ``height_m``, ``pitch_deg`` (degrees at the user's edge)."""
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise InputError(f"camera must be a table of named fields, got {type(data).__name__}")
        known = {"width_px", "height_px", "hfov_deg", "distortion", "height_m", "pitch_deg"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise InputError(
                f"unknown camera field(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
            )
        values: dict[str, Any] = {}
        for key, value in data.items():
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"camera.{key} must be a number, got {value!r}")
            if key.endswith("_deg"):
                values[key[:-4] + "_rad"] = math.radians(value)
            else:
                values[key] = value
        return cls(**values)
