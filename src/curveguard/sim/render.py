"""Render a forward camera's view of a :class:`~curveguard.sim.scene.World`: vectorised ray casting.

Every pixel's ray (from :func:`~curveguard.perception.camera.pixel_rays`) is turned into the world
and cut with the ground, taken as the plane under the tyre (the road is locally flat: grade changes over the
visible stretch are not drawn). The hit point's road coordinates (s, n) from the scene's k-d tree
give the surface: asphalt, markings, shoulder, verge, terrain. Markings are box-filtered over the
pixel's footprint on the ground (t/f across, t/(f·sin γ) along the view, γ the grazing angle), which
is the analytic antialiasing that keeps far dashes from flickering. Rays above the horizon see the
sky and a distant relief silhouette. Roadside objects are boards drawn far to near. Then the sensor:
illumination, vignetting, blur, noise and a JPEG round trip.

A game engine would do more, but none installs from the registries and runs offline here without a
display; 320×180 frames render at about 30 per second on one core (benchmarks/bench_render.py).
"""

from __future__ import annotations

import io

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw
from scipy.ndimage import gaussian_filter, uniform_filter1d

from curveguard.params import Camera
from curveguard.perception.camera import Pose, pixel_rays, project
from curveguard.sim.scene import World

FAR_M = 600.0
"""Ground beyond this distance is drawn as haze."""


def _coverage(distance_m: np.ndarray, half_m: float | np.ndarray, footprint_m: np.ndarray) -> np.ndarray:
    """Share of a pixel covered by a band |x| ≤ half_m, box-filtered over the footprint."""
    w = np.maximum(footprint_m, 1e-3)
    lo = np.clip((distance_m + half_m) / w + 0.5, 0, 1)
    hi = np.clip((distance_m - half_m) / w + 0.5, 0, 1)
    return (lo - hi).astype(np.float32)


def _dash_coverage(s_m: np.ndarray, dash_m: float, gap_m: float, footprint_m: np.ndarray) -> np.ndarray:
    """Share of a pixel on the painted part of a dashed line (period dash + gap), box-filtered along s;
    a footprint longer than a period averages to the duty cycle."""
    period = dash_m + gap_m
    phase = np.mod(s_m, period) - dash_m / 2
    phase = np.where(phase > period / 2, phase - period, phase)
    cov = _coverage(phase, dash_m / 2, footprint_m)
    blend = np.clip(footprint_m / period, 0, 1)
    return cov * (1 - blend) + blend * dash_m / period


def _sample(tile: np.ndarray, x: NDArray, y: NDArray, scale: float) -> np.ndarray:
    """Bilinear look-up of a tileable texture at plane coordinates × ``scale`` texels per metre."""
    size = tile.shape[0]
    fx, fy = (x * scale).astype(np.float32), (y * scale).astype(np.float32)
    ix, iy = np.floor(fx), np.floor(fy)
    wx, wy = fx - ix, fy - iy
    i0 = ix.astype(np.int64) % size
    j0 = iy.astype(np.int64) % size
    i1, j1 = (i0 + 1) % size, (j0 + 1) % size
    top = tile[j0, i0] * (1 - wx) + tile[j0, i1] * wx
    bottom = tile[j1, i0] * (1 - wx) + tile[j1, i1] * wx
    return (top * (1 - wy) + bottom * wy).astype(np.float32)


def _ground(
    world: World, x: NDArray, y: NDArray, t: NDArray, grazing: NDArray, focal_px: float
) -> np.ndarray:
    """Colour of ground points (linear RGB, shape (k, 3))."""
    st, scene = world.style, world.scene
    s, n, _ = scene.road_coords(x, y)
    s = s.astype(np.float32)
    n = n.astype(np.float32)
    across = (t / focal_px).astype(np.float32)
    along = (across / np.maximum(grazing, 1e-3)).astype(np.float32)
    b_r = np.interp(s, scene.s_m, scene.lane_width_m).astype(np.float32)
    b_l = np.interp(s, scene.s_m, scene.left_width_m).astype(np.float32)
    fade = np.clip(1.5 - along / 0.6, 0, 1)  # texture fades where a pixel covers more than its grain
    tex = _sample(world.texture, x, y, 8.0) * fade
    gtex = _sample(world.texture, y, x, 2.0) * np.clip(1.5 - along / 2.0, 0, 1)

    pave_r = b_r + st.shoulder_m
    pave_l = -(b_l + st.shoulder_m)
    centre_pave = 0.5 * (pave_r + pave_l)
    on_pave = _coverage(n - centre_pave, 0.5 * (pave_r - pave_l), across)[:, None]
    verge_edge = np.maximum(n - pave_r, pave_l - n)
    on_terrain = np.clip((verge_edge - st.verge_m) / 1.0 + 0.5, 0, 1)[:, None]

    asphalt = np.asarray(st.asphalt_rgb, np.float32) * (1 + st.asphalt_texture * tex)[:, None]
    verge = np.asarray(st.verge_rgb, np.float32) * (1 + st.ground_texture * gtex)[:, None]
    terrain = np.asarray(st.terrain_rgb, np.float32) * (1 + st.ground_texture * gtex)[:, None]
    off = verge * (1 - on_terrain) + terrain * on_terrain
    colour = asphalt * on_pave + off * (1 - on_pave)

    half = st.line_width_m / 2
    paint = np.zeros(s.shape, np.float32)
    if st.centre_line == "dashed":
        paint += _coverage(n, half, across) * _dash_coverage(s, st.dash_m, st.gap_m, along)
    elif st.centre_line == "solid":
        paint += _coverage(n, half, across)
    elif st.centre_line == "double":
        paint += _coverage(n - 1.5 * half, half, across) + _coverage(n + 1.5 * half, half, across)
    centre_paint = np.clip(paint, 0, 1)
    edge_paint = np.zeros_like(centre_paint)
    if st.edge_lines:
        edge_paint = np.clip(_coverage(n - b_r, half, across) + _coverage(n + b_l, half, across), 0, 1)
    if st.wear > 0:
        worn = np.clip(1 - st.wear * (1 + 0.8 * _sample(world.shadow, x, y, 20.0)), 0, 1)
        centre_paint, edge_paint = (
            (centre_paint * worn).astype(np.float32),
            (edge_paint * worn).astype(np.float32),
        )
    colour = colour * (1 - centre_paint)[:, None] + centre_paint[:, None] * np.asarray(
        st.centre_rgb, np.float32
    )
    colour = colour * (1 - edge_paint)[:, None] + edge_paint[:, None] * np.asarray(st.edge_rgb, np.float32)
    if st.shadow_density > 0:
        shade = np.clip(_sample(world.shadow, x, y, 0.7) * 2.0 - 0.5, 0, 1)
        colour *= (1 - st.shadow_density * shade)[:, None]
    return colour.astype(np.float32)


def _sky(world: World, dirs: np.ndarray) -> np.ndarray:
    st = world.style
    elevation = np.arcsin(np.clip(dirs[:, 2], -1, 1))
    azimuth = np.arctan2(dirs[:, 1], dirs[:, 0])
    mix = np.clip(elevation / 0.5, 0, 1)[:, None] ** 0.7
    sky = (
        np.asarray(st.sky_horizon_rgb, np.float32) * (1 - mix) + np.asarray(st.sky_top_rgb, np.float32) * mix
    )
    if st.relief_height_rad > 0:
        crest = np.zeros_like(azimuth)
        for k, phase in enumerate(world.relief_phase, start=1):
            crest += np.sin(k * 1.7 * azimuth + phase) / k
        crest = st.relief_height_rad * (0.55 + 0.35 * crest)
        haze = np.asarray(st.sky_horizon_rgb, np.float32)
        relief = 0.6 * np.asarray(st.relief_rgb, np.float32) + 0.4 * haze
        inside = np.clip((crest - elevation) / 0.004, 0, 1)[:, None]
        sky = sky * (1 - inside) + relief * inside
    return sky.astype(np.float32)


def _draw_objects(img: Image.Image, world: World, cam: Camera, pose: Pose, s_cam_m: float) -> None:
    obj = world.objects
    if obj.s_m.size == 0:
        return
    near = (obj.s_m > s_cam_m - 5) & (obj.s_m < s_cam_m + 250)
    idx = np.nonzero(near)[0]
    if idx.size == 0:
        return
    scene = world.scene
    x, y = scene.point(obj.s_m[idx], obj.n_m[idx])
    h = scene.heading_at(obj.s_m[idx])
    ground_z = 0.0  # the ground plane under the tyre
    # Boards face the road: their plane is across the road's direction there.
    ax, ay = np.sin(h), -np.cos(h)
    half = obj.width_m[idx] / 2
    corners = np.zeros((idx.size, 4, 3))
    corners[:, 0, :2] = np.column_stack([x - ax * half, y - ay * half])
    corners[:, 1, :2] = np.column_stack([x + ax * half, y + ay * half])
    corners[:, 2, :2] = corners[:, 1, :2]
    corners[:, 3, :2] = corners[:, 0, :2]
    corners[:, :2, 2] = ground_z
    corners[:, 2:, 2] = ground_z + obj.height_m[idx][:, None]
    cam_pts = pose.to_camera(corners)
    depth = cam_pts[:, :, 2].min(axis=1)
    u, v, front = project(cam, cam_pts)
    draw = ImageDraw.Draw(img)
    light = world.style.light
    for k in np.argsort(-depth):
        if not front[k].all() or depth[k] < 0.5:
            continue
        uk, vk = u[k], v[k]
        if uk.max() < 0 or uk.min() > cam.width_px or vk.max() < 0 or vk.min() > cam.height_px:
            continue
        fog = float(np.exp(-depth[k] / world.style.fog_m))
        base = obj.rgb[idx[k]] * light * fog + np.asarray(world.style.sky_horizon_rgb) * light * (1 - fog)
        colour = tuple(int(c) for c in np.clip(base * 255, 0, 255))
        if obj.kind[idx[k]] == 0:
            draw.polygon([(float(a), float(b)) for a, b in zip(uk, vk, strict=True)], fill=colour)
        else:  # a tree: a trunk and a crown tapering upwards
            trunk = tuple(int(c * 0.6) for c in colour)
            mid_u, top_u = 0.5 * (uk[0] + uk[1]), 0.5 * (uk[2] + uk[3])
            foot_v, top_v = 0.5 * (vk[0] + vk[1]), 0.5 * (vk[2] + vk[3])
            trunk_w = 0.08 * (uk[1] - uk[0])
            crown_v = foot_v + 0.25 * (top_v - foot_v)
            draw.polygon(
                [
                    (mid_u - trunk_w, foot_v),
                    (mid_u + trunk_w, foot_v),
                    (top_u + trunk_w, crown_v),
                    (top_u - trunk_w, crown_v),
                ],
                fill=trunk,
            )
            draw.polygon([(float(uk[0]), crown_v), (float(uk[1]), crown_v), (top_u, top_v)], fill=colour)


def render(
    world: World, cam: Camera, pose: Pose, rng: np.random.Generator, *, s_cam_m: float | None = None
) -> NDArray[np.uint8]:
    """The camera's image of the world, (height, width, 3) uint8 sRGB. ``rng`` draws the sensor noise
    (use a generator seeded per frame for reproducible frames); ``s_cam_m`` (the camera's arc length,
    found from the pose when not given) limits the objects drawn to those near."""
    st = world.style
    rays = pixel_rays(cam).reshape(-1, 3)
    dirs = (rays @ pose.rotation.T.astype(np.float32)).astype(np.float32)
    height = float(pose.position_m[2])
    dz = dirs[:, 2]
    ground = dz < -1e-5
    t = np.full(dz.shape, np.inf, np.float32)
    t[ground] = height / -dz[ground]
    near = ground & (t < FAR_M)
    out = np.empty((dirs.shape[0], 3), np.float32)
    out[~near] = _sky(world, dirs[~near])
    idx = np.nonzero(near)[0]
    tn = t[idx]
    gx = pose.position_m[0] + tn * dirs[idx, 0]
    gy = pose.position_m[1] + tn * dirs[idx, 1]
    colour = _ground(world, gx, gy, tn, -dz[idx], cam.focal_px)
    fog = np.exp(-tn / st.fog_m)[:, None]
    horizon_haze = np.clip((FAR_M - tn) / (0.3 * FAR_M), 0, 1)[:, None]
    haze = np.asarray(st.sky_horizon_rgb, np.float32)
    far_ground = 0.5 * np.asarray(st.terrain_rgb, np.float32) + 0.5 * haze
    out[idx] = colour * fog + haze * (1 - fog)
    out[idx] = out[idx] * horizon_haze + far_ground * (1 - horizon_haze)
    if (ground & ~near).any():
        far = ground & ~near
        out[far] = far_ground
    img = out.reshape(cam.height_px, cam.width_px, 3) * st.light
    if st.vignetting > 0:
        yy, xx = np.mgrid[0 : cam.height_px, 0 : cam.width_px].astype(np.float32)
        r2 = ((xx - cam.width_px / 2) ** 2 + (yy - cam.height_px / 2) ** 2) / (cam.width_px / 2) ** 2
        img *= (1 - st.vignetting * 0.5 * r2)[..., None]
    srgb = np.clip(img, 0, 1)
    pil = Image.fromarray((srgb * 255 + 0.5).astype(np.uint8))
    if s_cam_m is None:
        s_cam_m = float(world.scene.road_coords(pose.position_m[:1], pose.position_m[1:2])[0][0])
    _draw_objects(pil, world, cam, pose, s_cam_m)
    arr = np.asarray(pil, dtype=np.float32) / 255.0
    if st.blur_px > 0:
        arr = gaussian_filter(arr, (st.blur_px, st.blur_px, 0))
    if st.motion_blur_px > 1:
        arr = uniform_filter1d(arr, st.motion_blur_px, axis=0)
    if st.noise_sigma > 0:
        arr = arr + rng.normal(0, st.noise_sigma, arr.shape).astype(np.float32)
    frame = (np.clip(arr, 0, 1) * 255 + 0.5).astype(np.uint8)
    if st.jpeg_quality > 0:
        buf = io.BytesIO()
        Image.fromarray(frame).save(buf, format="JPEG", quality=st.jpeg_quality)
        frame = np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("RGB"))
    return frame
