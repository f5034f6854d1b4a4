"""Lane width and traffic side from OSM tags.

The planner needs the width b_r of the rider's lane. OSM gives it, in order of preference, as
``width:lanes`` (one width per lane, ``3.5|3.25``), as the road's ``width`` split over its ``lanes``,
or not at all; then :data:`CLASS_LANE_WIDTH_M` gives a default by road class (typical design widths
of European road guidelines). Widths are kept within 2.5–5 m, the range of real traffic lanes.
"""

from __future__ import annotations

import math
import re

CLASS_LANE_WIDTH_M: dict[str, float] = {
    "motorway": 3.75, "motorway_link": 3.5, "trunk": 3.5, "trunk_link": 3.5,
    "primary": 3.5, "primary_link": 3.25, "secondary": 3.25, "secondary_link": 3.0,
    "tertiary": 3.0, "tertiary_link": 3.0, "unclassified": 2.75, "residential": 2.75,
    "living_street": 2.75, "service": 2.75, "road": 3.0,
}  # fmt: skip
MIN_LANE_M, MAX_LANE_M = 2.5, 5.0

LEFT_HAND_TRAFFIC = frozenset(
    "AG AI AU BB BD BM BN BS BT BW CY DM FJ FK GB GD GG GY HK IE IM IN ID JE JM JP KE KI KN KY LC LK LS "
    "MO MS MT MU MV MW MY MZ NA NP NR NZ PG PK SB SC SG SH SR SZ TC TH TL TO TT TV TZ UG VC VG VI WS ZA "
    "ZM ZW".split()
)
"""Countries (ISO 3166-1 alpha-2) that drive on the left: their profiles are mirrored (DESIGN §2)."""

_LENGTH = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*(m|meters?|metres?|ft|')?\s*$", re.IGNORECASE)
_FEET_INCHES = re.compile(r"^\s*(\d+)'\s*(\d+)\"\s*$")


def parse_length_m(value: str | None) -> float | None:
    """A length tag in metres (``3.5``, ``3.5 m``, ``12 ft``, ``10'6"``); ``None`` if unreadable.

    >>> parse_length_m("6.5"), parse_length_m("12 ft"), parse_length_m("10'6\\""), parse_length_m("wide")
    (6.5, 3.6576, 3.2004, None)
    """
    if value is None:
        return None
    m = _FEET_INCHES.match(value)
    if m:
        return round((int(m.group(1)) * 12 + int(m.group(2))) * 0.0254, 6)
    m = _LENGTH.match(value.replace(",", "."))
    if not m:
        return None
    number = float(m.group(1))
    unit = (m.group(2) or "m").lower()
    return round(number * 0.3048, 6) if unit in ("ft", "'") else number


def lane_width_m(tags: dict[str, str], oneway: bool) -> tuple[float, str]:
    """Width of one lane, m, and its source (``width:lanes``, ``width``, ``default``).

    >>> lane_width_m({"highway": "primary", "width:lanes": "3.5|3.0"}, oneway=True)
    (3.25, 'width:lanes')
    >>> lane_width_m({"highway": "residential", "width": "6", "lanes": "2"}, oneway=False)
    (3.0, 'width')
    >>> lane_width_m({"highway": "tertiary"}, oneway=False)
    (3.0, 'default')
    """
    per_lane = tags.get("width:lanes") or tags.get("width:lanes:forward")
    if per_lane:
        values = [parse_length_m(v) for v in per_lane.split("|")]
        good = [v for v in values if v is not None and v > 0]
        if good:
            return _clamp(sum(good) / len(good)), "width:lanes"
    width = parse_length_m(tags.get("width")) or parse_length_m(tags.get("est_width"))
    if width is not None and width > 0:
        lanes = _lanes(tags, oneway)
        return _clamp(width / lanes), "width"
    return CLASS_LANE_WIDTH_M.get(tags.get("highway", "road"), 3.0), "default"


def _lanes(tags: dict[str, str], oneway: bool) -> int:
    try:
        n = int(float(tags.get("lanes", "")))
    except ValueError:
        n = 0
    if n <= 0:
        n = 1 if oneway else 2
    return n


def _clamp(width: float) -> float:
    return float(min(max(width, MIN_LANE_M), MAX_LANE_M)) if math.isfinite(width) else 3.0


def incline_grade(value: str | None) -> float | None:
    """OSM ``incline`` as a grade along the way's direction (``10%`` → 0.10, ``-5%``, ``up``/``down``
    without a number → ``None``: no magnitude to use).

    >>> incline_grade("12%"), incline_grade("-5 %"), incline_grade("up"), incline_grade("4°")
    (0.12, -0.05, None, 0.069927)
    """
    if not value:
        return None
    v = value.strip().replace(",", ".")
    m = re.match(r"^([+-]?\d+(?:\.\d+)?)\s*(%|°)?$", v)
    if not m:
        return None
    number = float(m.group(1))
    if m.group(2) == "°":
        return round(math.tan(math.radians(number)), 6)
    grade = number / 100.0
    return grade if abs(grade) < 1 else None
