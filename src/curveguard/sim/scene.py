"""A road world to render: the reference line in the plane, its lanes, appearance and roadside objects.

The rider's lane lies right of the reference line (DESIGN §2: 0 ≤ n ≤ b_r), the opposite lane left of
it. A :class:`Style` is everything about looks (markings, surfaces, sky, weather, sensor), drawn at
random by :func:`random_style` so that models trained on the renders meet many looks; a
:class:`World` joins a road, a style, texture tiles and objects placed once, so that consecutive
frames agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import gaussian_filter
from scipy.spatial import cKDTree

from curveguard.errors import InputError
from curveguard.road.geometry import centreline_xy
from curveguard.road.profile import RoadProfile

FloatArray = NDArray[np.float64]
RGB = tuple[float, float, float]

#: Centre line kinds.
CENTRE_LINES = ("dashed", "solid", "double", "none")


@dataclass(frozen=True)
class Style:
    """Appearance of a world and its camera sensor. Colours are display (sRGB) values in 0 … 1."""

    asphalt_rgb: RGB = (0.32, 0.32, 0.33)
    asphalt_texture: float = 0.15
    """Relative contrast of the asphalt texture (0 … 0.5)."""
    centre_line: str = "dashed"
    """One of :data:`CENTRE_LINES`."""
    centre_rgb: RGB = (0.9, 0.9, 0.88)
    edge_lines: bool = True
    edge_rgb: RGB = (0.9, 0.9, 0.88)
    line_width_m: float = 0.12
    dash_m: float = 3.0
    gap_m: float = 9.0
    wear: float = 0.1
    """Share of the markings' paint worn away (0 … 0.9)."""
    shoulder_m: float = 0.3
    """Paved width beyond each edge line, m."""
    verge_rgb: RGB = (0.25, 0.38, 0.18)
    verge_m: float = 4.0
    """Width of the verge beyond the pavement before open terrain, m."""
    terrain_rgb: RGB = (0.30, 0.42, 0.22)
    ground_texture: float = 0.3
    sky_top_rgb: RGB = (0.35, 0.55, 0.85)
    sky_horizon_rgb: RGB = (0.75, 0.82, 0.9)
    relief_rgb: RGB = (0.35, 0.42, 0.5)
    relief_height_rad: float = 0.05
    """Typical elevation angle of the distant relief's crest, rad (0: flat horizon)."""
    fog_m: float = 2000.0
    """Visibility distance (contrast falls to 1/e), m."""
    light: float = 1.0
    """Overall illumination gain (0.3 … 1.6)."""
    shadow_density: float = 0.0
    """Darkening of the ground under shadows (0 … 0.7); 0 for none."""
    post_spacing_m: float = 50.0
    """Spacing of delineator posts beside the road, m (0: none)."""
    tree_density_per_km: float = 40.0
    noise_sigma: float = 0.01
    """Sensor noise, standard deviation in 0 … 1 units."""
    blur_px: float = 0.0
    motion_blur_px: int = 0
    vignetting: float = 0.2
    jpeg_quality: int = 0
    """JPEG quality of a compression round trip (0: none)."""

    def __post_init__(self) -> None:
        if self.centre_line not in CENTRE_LINES:
            raise InputError(f"Style.centre_line must be one of {', '.join(CENTRE_LINES)}")


def _colour(rng: np.random.Generator, base: RGB, spread: float) -> RGB:
    c = np.clip(np.asarray(base) * rng.uniform(1 - spread, 1 + spread) + rng.normal(0, spread / 10, 3), 0, 1)
    return (float(c[0]), float(c[1]), float(c[2]))


def random_style(rng: np.random.Generator) -> Style:
    """A random look: road surface, markings (dashed, solid, double or none; white or yellow; worn),
    verge and terrain (grass, dry grass, gravel, rock, snow), sky and relief, fog, light, shadows and
    sensor effects."""
    white = _colour(rng, (0.88, 0.88, 0.86), 0.1)
    yellow = _colour(rng, (0.85, 0.7, 0.15), 0.1)
    centre = str(rng.choice(CENTRE_LINES, p=[0.55, 0.2, 0.15, 0.1]))
    grounds = [
        (0.25, 0.38, 0.18),
        (0.45, 0.42, 0.25),
        (0.45, 0.43, 0.4),
        (0.38, 0.36, 0.34),
        (0.85, 0.87, 0.9),
    ]
    verge = grounds[int(rng.choice(len(grounds), p=[0.45, 0.2, 0.15, 0.12, 0.08]))]
    terrain = grounds[int(rng.integers(len(grounds)))]
    dash = float(rng.choice([3.0, 4.5, 6.0]))
    overcast = rng.random() < 0.35
    sky_top = _colour(rng, (0.7, 0.72, 0.75) if overcast else (0.32, 0.52, 0.85), 0.15)
    asphalt_grey = rng.uniform(0.18, 0.5)
    return Style(
        asphalt_rgb=_colour(rng, (asphalt_grey, asphalt_grey, asphalt_grey * 1.03), 0.05),
        asphalt_texture=float(rng.uniform(0.03, 0.3)),
        centre_line=centre,
        centre_rgb=yellow if rng.random() < 0.25 else white,
        edge_lines=bool(rng.random() < 0.8),
        edge_rgb=white,
        line_width_m=float(rng.uniform(0.1, 0.2)),
        dash_m=dash,
        gap_m=float(dash * rng.choice([1.0, 2.0, 3.0])),
        wear=float(rng.uniform(0, 0.7) if rng.random() < 0.5 else 0.0),
        shoulder_m=float(rng.uniform(0.0, 1.0)),
        verge_rgb=_colour(rng, verge, 0.15),
        verge_m=float(rng.uniform(1.0, 8.0)),
        terrain_rgb=_colour(rng, terrain, 0.2),
        ground_texture=float(rng.uniform(0.1, 0.5)),
        sky_top_rgb=sky_top,
        sky_horizon_rgb=_colour(rng, (0.8, 0.83, 0.87), 0.08),
        relief_rgb=_colour(rng, (0.35, 0.4, 0.48), 0.25),
        relief_height_rad=float(rng.uniform(0.0, 0.18)),
        fog_m=float(rng.choice([300.0, 800.0, 3000.0, 10000.0], p=[0.1, 0.2, 0.4, 0.3])),
        light=float(rng.uniform(0.55, 1.35)),
        shadow_density=float(rng.uniform(0.2, 0.6) if rng.random() < 0.35 else 0.0),
        post_spacing_m=float(rng.choice([0.0, 25.0, 50.0, 100.0])),
        tree_density_per_km=float(rng.choice([0.0, 20.0, 80.0, 200.0])),
        noise_sigma=float(rng.uniform(0.0, 0.04)),
        blur_px=float(rng.uniform(0.0, 1.2)),
        motion_blur_px=int(rng.choice([0, 0, 0, 2, 4])),
        vignetting=float(rng.uniform(0.0, 0.4)),
        jpeg_quality=int(rng.choice([0, 40, 70, 90])),
    )


@dataclass(frozen=True, eq=False)
class RoadScene:
    """The reference line (the rider's lane divider) sampled densely, with the lane widths."""

    s_m: FloatArray
    x_m: FloatArray
    y_m: FloatArray
    heading_rad: FloatArray
    """Road heading, counter-clockwise from east."""
    lane_width_m: FloatArray
    """b_r, the rider's lane (right of the line)."""
    left_width_m: FloatArray
    """Width of the opposite lane (left of the line)."""
    z_m: FloatArray | None = None
    """Elevation of the line, m (optional; rendering treats the ground as locally flat)."""
    tree: cKDTree = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.s_m.size < 2:
            raise InputError("a road scene needs at least two points")
        object.__setattr__(self, "tree", cKDTree(np.column_stack([self.x_m, self.y_m])))

    @classmethod
    def from_profile(
        cls, road: RoadProfile, *, left_width_m: float | None = None, ds_m: float = 0.5
    ) -> RoadScene:
        """The plane layout of a procedural road profile (its curvature integrated from the origin,
        heading east)."""
        fine = road.resample(ds_m)
        x, y, heading = centreline_xy(fine.curvature, ds_m)
        left = fine.width_m if left_width_m is None else np.full(fine.s_m.size, left_width_m)
        z = np.concatenate([[0.0], np.cumsum(0.5 * (fine.grade[1:] + fine.grade[:-1]) * ds_m)])
        return cls(fine.s_m, x, y, heading, fine.width_m, left, z)

    @classmethod
    def from_xy(
        cls,
        x_m: FloatArray,
        y_m: FloatArray,
        lane_width_m: FloatArray,
        *,
        left_width_m: FloatArray | None = None,
        z_m: FloatArray | None = None,
    ) -> RoadScene:
        """A scene from a smooth reference line given as plane points (e.g. a map route's profile
        projected to metres); s is their cumulative chord length."""
        x, y = np.asarray(x_m, dtype=np.float64), np.asarray(y_m, dtype=np.float64)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
        heading = np.unwrap(np.arctan2(np.gradient(y, s), np.gradient(x, s)))
        width = np.asarray(lane_width_m, dtype=np.float64) * np.ones_like(s)
        left = width if left_width_m is None else np.asarray(left_width_m, dtype=np.float64) * np.ones_like(s)
        return cls(s, x, y, heading, width, left, z_m)

    def point(self, s_m: float | FloatArray, n_m: float | FloatArray) -> tuple[FloatArray, FloatArray]:
        """Plane coordinates of the point at arc length s and lateral offset n (positive right)."""
        x = np.interp(s_m, self.s_m, self.x_m)
        y = np.interp(s_m, self.s_m, self.y_m)
        h = np.interp(s_m, self.s_m, self.heading_rad)
        return x + np.asarray(n_m) * np.sin(h), y - np.asarray(n_m) * np.cos(h)

    def heading_at(self, s_m: float | FloatArray) -> FloatArray:
        return np.asarray(np.interp(s_m, self.s_m, self.heading_rad))

    def road_coords(self, x_m: FloatArray, y_m: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Arc length s, lateral offset n (positive right of the line) and the distance to the nearest
        line sample, for plane points; the nearest sample is refined along its tangent."""
        dist, idx = self.tree.query(np.column_stack([x_m, y_m]))
        h = self.heading_rad[idx]
        dx, dy = x_m - self.x_m[idx], y_m - self.y_m[idx]
        c, s = np.cos(h), np.sin(h)
        return self.s_m[idx] + dx * c + dy * s, dx * s - dy * c, dist


def _noise_tile(rng: np.random.Generator, size: int = 256) -> NDArray[np.float32]:
    """Tileable multi-octave value noise with zero mean and unit standard deviation."""
    tile = np.zeros((size, size))
    for sigma, weight in ((0.7, 0.5), (2.0, 0.8), (6.0, 1.0), (16.0, 1.0)):
        tile += weight * gaussian_filter(rng.normal(size=(size, size)), sigma, mode="wrap") * sigma
    tile = (tile - tile.mean()) / tile.std()
    return tile.astype(np.float32)


@dataclass(frozen=True, eq=False)
class Objects:
    """Roadside objects as vertical boards: position (s, n), width and height in m, colour, kind."""

    s_m: FloatArray
    n_m: FloatArray
    width_m: FloatArray
    height_m: FloatArray
    rgb: NDArray[np.float64]
    kind: NDArray[np.int8]
    """0: delineator post, 1: tree."""


@dataclass(frozen=True, eq=False)
class World:
    """A scene, its style, texture tiles and its roadside objects, fixed for a whole sequence."""

    scene: RoadScene
    style: Style
    texture: NDArray[np.float32]
    shadow: NDArray[np.float32]
    objects: Objects
    relief_phase: FloatArray
    """Phases of the relief silhouette's harmonics, rad."""


def make_world(scene: RoadScene, style: Style, rng: np.random.Generator) -> World:
    """Place the objects along the scene and draw the textures."""
    length = float(scene.s_m[-1] - scene.s_m[0])
    s_list, n_list, w_list, h_list, kinds, colours = [], [], [], [], [], []
    if style.post_spacing_m > 0:
        s_posts = np.arange(
            scene.s_m[0] + rng.uniform(0, style.post_spacing_m), scene.s_m[-1], style.post_spacing_m
        )
        for post_side in (1.0, -1.0):
            b = np.interp(s_posts, scene.s_m, scene.lane_width_m if post_side > 0 else scene.left_width_m)
            s_list.append(s_posts)
            n_list.append(post_side * (b + style.shoulder_m + 0.6))
            w_list.append(np.full(s_posts.size, 0.12))
            h_list.append(np.full(s_posts.size, 1.0))
            kinds.append(np.zeros(s_posts.size, np.int8))
            colours.append(np.tile([0.9, 0.9, 0.88], (s_posts.size, 1)))
    n_trees = rng.poisson(style.tree_density_per_km * length / 1000.0)
    if n_trees:
        s_t = rng.uniform(scene.s_m[0], scene.s_m[-1], n_trees)
        side = rng.choice([-1.0, 1.0], n_trees)
        b_side = np.where(
            side > 0,
            np.interp(s_t, scene.s_m, scene.lane_width_m),
            np.interp(s_t, scene.s_m, scene.left_width_m),
        )
        s_list.append(s_t)
        n_list.append(side * (b_side + style.shoulder_m + rng.uniform(2.5, 25.0, n_trees)))
        w_list.append(rng.uniform(2.0, 6.0, n_trees))
        h_list.append(rng.uniform(4.0, 14.0, n_trees))
        kinds.append(np.ones(n_trees, np.int8))
        green = np.array([0.12, 0.25, 0.1]) * rng.uniform(0.6, 1.5, (n_trees, 1))
        colours.append(np.clip(green + rng.normal(0, 0.03, (n_trees, 3)), 0, 1))
    if s_list:
        objects = Objects(
            np.concatenate(s_list),
            np.concatenate(n_list),
            np.concatenate(w_list),
            np.concatenate(h_list),
            np.concatenate(colours),
            np.concatenate(kinds),
        )
    else:
        empty = np.zeros(0)
        objects = Objects(empty, empty, empty, empty, np.zeros((0, 3)), np.zeros(0, np.int8))
    shadow = _noise_tile(rng)
    return World(scene, style, _noise_tile(rng), shadow, objects, rng.uniform(0, 2 * np.pi, 6))
