import math

import pytest

from curveguard.road.speed import (
    DEFAULT_LIMITS_KMH,
    MPH_KMH,
    NO_LIMIT_KMH,
    advisory_kmh,
    effective_limit_kmh,
    parse_maxspeed,
)

# real maxspeed values as they occur in OSM (taginfo's most frequent values and the wiki's examples)
REAL_VALUES = {
    "50": (50.0, "explicit"),
    "30": (30.0, "explicit"),
    "20": (20.0, "explicit"),
    "70": (70.0, "explicit"),
    "10": (10.0, "explicit"),
    "100": (100.0, "explicit"),
    "50 km/h": (50.0, "explicit"),
    "60 kmh": (60.0, "explicit"),
    "30 mph": (30 * MPH_KMH, "explicit"),
    "20mph": (20 * MPH_KMH, "explicit"),
    "5 knots": (5 * 1.852, "explicit"),
    "DE:urban": (50.0, "implicit"),
    "DE:rural": (100.0, "implicit"),
    "DE:motorway": (math.inf, "implicit"),
    "DE:zone30": (30.0, "implicit"),
    "DE:zone:30": (30.0, "implicit"),
    "CH:rural": (80.0, "implicit"),
    "CH:urban": (50.0, "implicit"),
    "CH:motorway": (120.0, "implicit"),
    "FR:rural": (80.0, "implicit"),
    "FR:urban": (50.0, "implicit"),
    "FR:motorway": (130.0, "implicit"),
    "AT:rural": (100.0, "implicit"),
    "IT:rural": (90.0, "implicit"),
    "GB:nsl_single": (60 * MPH_KMH, "implicit"),
    "GB:nsl_dual": (70 * MPH_KMH, "implicit"),
    "BE-VLG:urban": (50.0, "implicit"),
    "none": (math.inf, "none"),
    "walk": (7.0, "walk"),
    "signals": (None, "signals"),
    "50;30": (30.0, "explicit"),
    "variable": (None, "invalid"),
    "0": (None, "invalid"),
}


@pytest.mark.parametrize("value", sorted(REAL_VALUES))
def test_maxspeed_values(value):
    kmh, source = REAL_VALUES[value]
    got = parse_maxspeed(value)
    assert got.source == source
    if kmh is None:
        assert got.kmh is None
    else:
        assert got.kmh == pytest.approx(kmh)


def test_no_tag_is_none():
    assert parse_maxspeed(None) is None and parse_maxspeed("  ") is None


def test_direction_specific_limits_win():
    tags = {"highway": "primary", "maxspeed": "80", "maxspeed:backward": "60"}
    assert effective_limit_kmh(tags, "DE", forward=True) == (80.0, "explicit")
    assert effective_limit_kmh(tags, "DE", forward=False) == (60.0, "explicit")


def test_defaults_by_country_and_class():
    assert effective_limit_kmh({"highway": "residential"}, "CH") == (50.0, "default")
    assert effective_limit_kmh({"highway": "tertiary"}, "FR") == (80.0, "default")
    assert effective_limit_kmh({"highway": "motorway"}, "DE") == (NO_LIMIT_KMH, "default")
    assert effective_limit_kmh({"highway": "trunk"}, "GB")[0] == pytest.approx(70 * MPH_KMH)
    # unknown country: the fallback table; signals fall back to the class default
    assert effective_limit_kmh({"highway": "primary", "maxspeed": "signals"}, "XX") == (80.0, "default")
    assert all(
        set(row) == {"urban", "rural", "motorway", "trunk", "living_street"}
        for row in DEFAULT_LIMITS_KMH.values()
    )


def test_advisory_for_curves():
    assert advisory_kmh({"maxspeed:advisory": "40"}) == 40.0
    assert advisory_kmh({"maxspeed:practical": "25 mph"}) == pytest.approx(25 * MPH_KMH)
    assert advisory_kmh({"maxspeed": "50"}) is None
