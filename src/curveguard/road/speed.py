"""Speed limits from OpenStreetMap tags: the ``maxspeed`` parser and the default-limit table.

OSM's ``maxspeed`` (https://wiki.openstreetmap.org/wiki/Key:maxspeed) holds a number in km/h, a
number with a unit (``30 mph``, ``10 knots``), an implicit national value (``DE:urban``,
``CH:rural``, ``FR:motorway``, ``GB:nsl_single``, ``DE:zone30``), or a word: ``none`` (no limit),
``walk`` (walking pace), ``signals`` (variable signs). Several values separated by ``;`` give the
lowest. Ways without a tag (most ways) get the default of their country and road class from
:data:`DEFAULT_LIMITS_KMH`, the one table of national defaults. Written here rather than taken from a
library: no maintained Python package parses these values offline.

Values are km/h at this edge (the map's unit); the road profile converts them to m/s.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

MPH_KMH = 1.609344
KNOT_KMH = 1.852
WALK_KMH = 7.0
"""``maxspeed=walk``: walking pace (Schrittgeschwindigkeit, 4–7 km/h in German case law; upper end)."""

Context = Literal["urban", "rural", "motorway", "trunk", "living_street"]

# National defaults, km/h: urban, rural (outside built-up areas), motorway, trunk/expressway,
# living street. ``math.inf`` where the law sets no limit (German motorways). Sources: the national
# traffic codes as summarised by the OSM wiki page "Default speed limits" (2024).
DEFAULT_LIMITS_KMH: dict[str, dict[Context, float]] = {
    "AT": {"urban": 50, "rural": 100, "motorway": 130, "trunk": 100, "living_street": WALK_KMH},
    "BE": {"urban": 50, "rural": 90, "motorway": 120, "trunk": 120, "living_street": 20},
    "CH": {"urban": 50, "rural": 80, "motorway": 120, "trunk": 100, "living_street": 20},
    "CZ": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": 20},
    "DE": {"urban": 50, "rural": 100, "motorway": math.inf, "trunk": 100, "living_street": WALK_KMH},
    "DK": {"urban": 50, "rural": 80, "motorway": 130, "trunk": 80, "living_street": 15},
    "ES": {"urban": 50, "rural": 90, "motorway": 120, "trunk": 100, "living_street": 20},
    "FI": {"urban": 50, "rural": 80, "motorway": 120, "trunk": 100, "living_street": 20},
    "FR": {"urban": 50, "rural": 80, "motorway": 130, "trunk": 110, "living_street": 20},
    "GB": {"urban": 30 * MPH_KMH, "rural": 60 * MPH_KMH, "motorway": 70 * MPH_KMH, "trunk": 70 * MPH_KMH,
           "living_street": 20 * MPH_KMH},
    "GR": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": 20},
    "HR": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": 10},
    "HU": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": 20},
    "IE": {"urban": 50, "rural": 80, "motorway": 120, "trunk": 100, "living_street": 20},
    "IT": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": WALK_KMH},
    "MC": {"urban": 50, "rural": 50, "motorway": 50, "trunk": 50, "living_street": 20},
    "NL": {"urban": 50, "rural": 80, "motorway": 100, "trunk": 100, "living_street": 15},
    "NO": {"urban": 50, "rural": 80, "motorway": 110, "trunk": 90, "living_street": WALK_KMH},
    "PL": {"urban": 50, "rural": 90, "motorway": 140, "trunk": 120, "living_street": 20},
    "PT": {"urban": 50, "rural": 90, "motorway": 120, "trunk": 100, "living_street": 20},
    "RO": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 100, "living_street": 20},
    "SE": {"urban": 50, "rural": 70, "motorway": 110, "trunk": 100, "living_street": WALK_KMH},
    "SI": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 110, "living_street": 10},
    "SK": {"urban": 50, "rural": 90, "motorway": 130, "trunk": 90, "living_street": 20},
    "US": {"urban": 25 * MPH_KMH, "rural": 55 * MPH_KMH, "motorway": 65 * MPH_KMH, "trunk": 55 * MPH_KMH,
           "living_street": 15 * MPH_KMH},
    "AU": {"urban": 50, "rural": 100, "motorway": 110, "trunk": 100, "living_street": 10},
    "NZ": {"urban": 50, "rural": 100, "motorway": 100, "trunk": 100, "living_street": 10},
    "JP": {"urban": 60, "rural": 60, "motorway": 100, "trunk": 60, "living_street": 10},
}  # fmt: skip
FALLBACK_COUNTRY = "FR"
"""Defaults used for a country missing from the table (a typical continental European set)."""
NO_LIMIT_KMH = 130.0
"""What the planner uses where the law sets no limit (``none``): the German advisory speed."""

ZONE_ALIASES: dict[str, Context] = {
    "urban": "urban", "rural": "rural", "motorway": "motorway", "trunk": "trunk",
    "living_street": "living_street", "nsl_single": "rural", "nsl_dual": "trunk", "nsl_restricted": "urban",
    "expressway": "trunk", "rural_road": "rural", "urban_road": "urban",
}  # fmt: skip

# Road class → context for default limits (urban unless the class is an inter-urban one)
CLASS_CONTEXT: dict[str, Context] = {
    "motorway": "motorway", "motorway_link": "motorway", "trunk": "trunk", "trunk_link": "trunk",
    "primary": "rural", "primary_link": "rural", "secondary": "rural", "secondary_link": "rural",
    "tertiary": "rural", "tertiary_link": "rural", "unclassified": "rural",
    "residential": "urban", "living_street": "living_street", "service": "urban", "road": "urban",
}  # fmt: skip

_NUMBER = re.compile(r"^\s*(\d+(?:\.\d+)?)\s*(km/h|kmh|kph|mph|knots|kn)?\s*$", re.IGNORECASE)
_ZONE = re.compile(r"^\s*([A-Z]{2}(?:-[A-Z0-9]{1,3})?):([a-z_]+?)(?::?(\d+))?\s*$")


@dataclass(frozen=True)
class SpeedLimit:
    """A parsed speed limit."""

    kmh: float | None
    """The limit, km/h; ``math.inf`` for ``none``; ``None`` where the tag gives no number (``signals``,
    unparseable) and a default must be used."""
    source: Literal["explicit", "implicit", "none", "walk", "signals", "invalid"]
    """How the value was given: a number, a national zone (``DE:urban``), ``none``, ``walk``,
    ``signals``, or something unreadable."""
    country: str | None = None
    """The country of an implicit value (``DE`` of ``DE:urban``)."""


def parse_maxspeed(value: str | None) -> SpeedLimit | None:
    """Parse one ``maxspeed`` value; ``None`` for no tag.

    >>> parse_maxspeed("50"), parse_maxspeed("30 mph").kmh
    (SpeedLimit(kmh=50.0, source='explicit', country=None), 48.28032)
    >>> parse_maxspeed("CH:rural")
    SpeedLimit(kmh=80.0, source='implicit', country='CH')
    >>> parse_maxspeed("DE:zone30").kmh, parse_maxspeed("none").kmh, parse_maxspeed("walk").kmh
    (30.0, inf, 7.0)
    >>> parse_maxspeed("50;30").kmh, parse_maxspeed("signals").source, parse_maxspeed("fast").source
    (30.0, 'signals', 'invalid')
    """
    if value is None or not value.strip():
        return None
    parts = [p.strip() for p in value.split(";") if p.strip()]
    if len(parts) > 1:
        parsed = [parse_maxspeed(p) for p in parts]
        numeric = [p for p in parsed if p is not None and p.kmh is not None]
        return min(numeric, key=lambda p: p.kmh or 0.0) if numeric else SpeedLimit(None, "invalid")
    text = parts[0]
    low = text.lower()
    if low == "none":
        return SpeedLimit(math.inf, "none")
    if low == "walk":
        return SpeedLimit(WALK_KMH, "walk")
    if low == "signals":
        return SpeedLimit(None, "signals")
    m = _NUMBER.match(text)
    if m:
        number = float(m.group(1))
        unit = (m.group(2) or "km/h").lower()
        factor = MPH_KMH if unit == "mph" else KNOT_KMH if unit in ("knots", "kn") else 1.0
        if number <= 0:
            return SpeedLimit(None, "invalid")
        return SpeedLimit(round(number * factor, 6), "explicit")
    z = _ZONE.match(text)
    if z:
        country, zone, zone_number = z.group(1).split("-")[0], z.group(2), z.group(3)
        if zone_number is not None or zone.startswith("zone"):
            digits = zone_number or zone.removeprefix("zone")
            if digits.isdigit():
                factor = MPH_KMH if country in ("GB", "US") else 1.0
                return SpeedLimit(round(float(digits) * factor, 6), "implicit", country)
        context = ZONE_ALIASES.get(zone)
        if context is not None:
            return SpeedLimit(default_limit_kmh(country, context), "implicit", country)
    return SpeedLimit(None, "invalid")


def default_limit_kmh(country: str | None, context: Context) -> float:
    """The national default for a context (``urban``, ``rural``, …), km/h; ``inf`` for no limit."""
    table = DEFAULT_LIMITS_KMH.get((country or "").upper(), DEFAULT_LIMITS_KMH[FALLBACK_COUNTRY])
    return float(table[context])


def class_default_kmh(country: str | None, highway: str) -> float:
    """The default limit of a road class (OSM ``highway`` value) in a country, km/h."""
    return default_limit_kmh(country, CLASS_CONTEXT.get(highway, "urban"))


def effective_limit_kmh(tags: dict[str, str], country: str | None, forward: bool = True) -> tuple[float, str]:
    """The limit a rider travelling ``forward`` (or backward) along the way must keep, km/h, and
    where it came from (``explicit``, ``implicit``, ``none``, ``walk``, ``default``).

    ``maxspeed:forward``/``:backward`` win over ``maxspeed``; ``signals`` and unreadable values fall
    back to the class default; ``none`` becomes :data:`NO_LIMIT_KMH`.

    >>> effective_limit_kmh({"highway": "primary", "maxspeed": "70"}, "CH")
    (70.0, 'explicit')
    >>> effective_limit_kmh({"highway": "secondary"}, "DE")
    (100.0, 'default')
    >>> effective_limit_kmh({"highway": "motorway", "maxspeed": "none"}, "DE")
    (130.0, 'none')
    """
    direction = "forward" if forward else "backward"
    for key in (f"maxspeed:{direction}", "maxspeed"):
        parsed = parse_maxspeed(tags.get(key))
        if parsed is not None and parsed.kmh is not None:
            if math.isinf(parsed.kmh):
                return NO_LIMIT_KMH, "none"
            return parsed.kmh, parsed.source
    value = class_default_kmh(country, tags.get("highway", "road"))
    return (NO_LIMIT_KMH if math.isinf(value) else value), "default"


def advisory_kmh(tags: dict[str, str]) -> float | None:
    """The advisory speed for curves (``maxspeed:advisory``, else ``maxspeed:practical``), km/h."""
    for key in ("maxspeed:advisory", "maxspeed:practical"):
        parsed = parse_maxspeed(tags.get(key))
        if parsed is not None and parsed.kmh is not None and math.isfinite(parsed.kmh):
            return parsed.kmh
    return None
