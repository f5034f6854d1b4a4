"""NMEA 0183 and gpsd JSON decoding, and the writers the replay server uses."""

from __future__ import annotations

import datetime as dt
import json
import math

import pynmea2
import pytest

from curveguard.live.nmea import (
    KNOT_MPS,
    WATCH_COMMAND,
    DecoderCounts,
    Fix,
    GpsdDecoder,
    NmeaDecoder,
    gga_sentence,
    make_decoder,
    rmc_sentence,
    tpv_json,
)

# The worked example of NMEA 0183 RMC and GGA (pynmea2's README, gpsd's NMEA notes): 12:35:19 UTC,
# 23 March 1994, 48°07.038' N 11°31.000' E, 22.4 knots, 84.4°; GGA: 8 satellites, HDOP 0.9, 545.4 m.
RMC = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A"
GGA = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47"
UTC = dt.datetime(1994, 3, 23, 12, 35, 19, tzinfo=dt.UTC)
EARTH_M_PER_DEG = 6_371_000.0 * math.pi / 180.0


def nmea(body: str) -> str:
    """A sentence with its checksum."""
    return f"${body}*{pynmea2.NMEASentence.checksum(body):02X}"


def gga(time: str, qual: int = 1, alt: str = "545.4", lat: str = "4807.038") -> str:
    return nmea(f"GPGGA,{time},{lat},N,01131.000,E,{qual},08,0.9,{alt},M,46.9,M,,")


def rmc(time: str, status: str = "A", date: str = "230394", talker: str = "GP") -> str:
    return nmea(f"{talker}RMC,{time},{status},4807.038,N,01131.000,E,022.4,084.4,{date},003.1,W")


def feed_all(decoder: NmeaDecoder | GpsdDecoder, lines: list[str]) -> list[Fix]:
    return [f for f in map(decoder.feed, lines) if f is not None]


def test_real_rmc_sentence_decodes() -> None:
    dec = NmeaDecoder()
    fix = dec.feed(RMC + "\r\n")
    assert fix is not None
    assert fix.utc == UTC and fix.utc.tzinfo is not None
    assert fix.lat == pytest.approx(48.1173, abs=1e-9)
    assert fix.lon == pytest.approx(11.516667, abs=1e-6)
    assert fix.speed_mps == pytest.approx(22.4 * KNOT_MPS)
    assert fix.speed_mps / KNOT_MPS == pytest.approx(22.4)
    assert fix.course_deg == pytest.approx(84.4)
    assert math.isnan(fix.ele_m) and math.isnan(fix.hdop)
    assert fix.source == "nmea"
    assert dec.counts == DecoderCounts(lines=1, sentences=1, fixes=1)


def test_rmc_with_gga_just_before_emits_once_with_its_elevation() -> None:
    dec = NmeaDecoder()
    lines = [rmc("123518"), gga("123519"), rmc("123519"), gga("123520", alt="546.0"), rmc("123520")]
    fixes = feed_all(dec, lines)
    assert [f.utc for f in fixes] == [UTC.replace(second=s) for s in (18, 19, 20)]
    assert math.isnan(fixes[0].ele_m) and [f.ele_m for f in fixes[1:]] == [545.4, 546.0]
    assert fixes[1].hdop == 0.9
    assert all(f.speed_mps == pytest.approx(22.4 * KNOT_MPS) for f in fixes)
    assert dec.counts.fixes == 3 and dec.counts.sentences == 5


def test_gga_of_another_time_gives_no_elevation() -> None:
    dec = NmeaDecoder()
    fixes = feed_all(dec, [rmc("123517"), gga("123518"), rmc("123519")])
    assert len(fixes) == 2 and math.isnan(fixes[1].ele_m)


def test_real_gga_sentence_and_gga_only_stream_emits() -> None:
    dec = NmeaDecoder(clock=lambda: dt.datetime(2024, 5, 1, 12, 0, tzinfo=dt.UTC))
    fixes = feed_all(dec, [GGA, gga("123520"), nmea("GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1")])
    assert len(fixes) == 2
    first = fixes[0]
    assert first.utc == dt.datetime(2024, 5, 1, 12, 35, 19, tzinfo=dt.UTC)  # the host's date
    assert first.lat == pytest.approx(48.1173) and first.lon == pytest.approx(11.516667, abs=1e-6)
    assert first.ele_m == 545.4 and first.hdop == 0.9
    assert math.isnan(first.speed_mps) and math.isnan(first.course_deg)
    assert dec.counts.ignored == 1 and dec.counts.fixes == 2


def test_gga_only_takes_the_date_of_zda_and_rolls_over_midnight() -> None:
    dec = NmeaDecoder(clock=lambda: dt.datetime(2030, 1, 1, tzinfo=dt.UTC))
    zda = nmea("GPZDA,235958.00,31,12,2023,00,00")
    fixes = feed_all(dec, [zda, gga("235959"), gga("000000"), gga("000001")])
    assert [f.utc.isoformat() for f in fixes] == [
        "2023-12-31T23:59:59+00:00",
        "2024-01-01T00:00:00+00:00",
        "2024-01-01T00:00:01+00:00",
    ]


def test_gga_then_rmc_of_the_same_time_emits_once_and_gga_no_longer_emits() -> None:
    dec = NmeaDecoder()
    lines = [gga("123519"), rmc("123519"), gga("123520"), gga("123521"), rmc("123521")]
    fixes = feed_all(dec, lines)
    assert [f.utc.second for f in fixes] == [19, 21]
    assert math.isnan(fixes[0].speed_mps)  # the first fix came from the GGA
    assert fixes[1].utc == UTC.replace(second=21) and fixes[1].ele_m == 545.4


def test_two_talkers_in_one_epoch_emit_once() -> None:
    dec = NmeaDecoder()
    fixes = feed_all(
        dec, [rmc("123519", talker="GN"), rmc("123519", talker="GP"), rmc("123520", talker="GL")]
    )
    assert [f.utc.second for f in fixes] == [19, 20]


@pytest.mark.parametrize("talker", ["GP", "GN", "GL", "GA", "BD"])
def test_every_talker_is_read(talker: str) -> None:
    assert NmeaDecoder().feed(rmc("123519", talker=talker)) is not None


def test_no_fix_is_counted() -> None:
    dec = NmeaDecoder()
    lines = [
        rmc("123519", status="V"),
        gga("123519", qual=0),
        nmea("GPRMC,,V,,,,,,,,,,N"),
        "$GPGGA,,,,,,0,00,99.99,,,,,,*48",
    ]
    assert feed_all(dec, lines) == []
    assert dec.counts == DecoderCounts(lines=4, sentences=4, no_fix=4)


def test_bad_lines_are_counted_malformed_and_the_good_ones_around_them_decode() -> None:
    dec = NmeaDecoder()
    lines = [
        gga("123519"),
        RMC[:-2] + "6B",  # checksum wrong
        RMC[:-3],  # checksum missing
        RMC[:30],  # truncated mid-sentence
        "\x00\xff\xfe\x1b[garbage\ufffd\ufffd",  # binary noise, as decoded with errors="replace"
        "GPRMC,123519,A,4807.038",  # no $
        nmea("GPRMC,123519,A,48x7.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),  # right sum, bad field
        nmea("GPRMC,123519,A,9907.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),  # latitude > 90
        nmea("GPGGA,123519,4807.038,N,01131.000,E,x,08,0.9,545.4,M,46.9,M,,"),  # bad quality
        "",
        "   \r\n",
        rmc("123519"),
        "$GPRMC,1235*",
        rmc("123520"),
    ]
    fixes = feed_all(dec, lines)
    assert [f.utc.second for f in fixes] == [19, 20]
    assert fixes[0].ele_m == 545.4
    c = dec.counts
    assert c.malformed == 9
    assert c.lines == 12 and c.lines == c.sentences + c.malformed  # blank lines not counted
    assert c.fixes == 2


def test_other_sentences_are_ignored() -> None:
    dec = NmeaDecoder()
    lines = [
        nmea("GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1"),
        nmea("GPGSV,2,1,08,01,40,083,46,02,17,308,41,12,07,344,39,14,22,228,45"),
        nmea("GPVTG,054.7,T,034.4,M,005.5,N,010.2,K"),
        nmea("GPXYZ,1,2"),  # a type pynmea2 does not know
        nmea(
            "PUBX,00,081350.00,4717.113210,N,00833.915187,E,546.589,G3,2.1,2.0,0.007,77.52,0.007,,0.92,1.19,0.77,9,0,0"
        ),
    ]
    assert feed_all(dec, lines) == []
    assert dec.counts == DecoderCounts(lines=5, sentences=5, ignored=5)


def test_writers_round_trip_through_the_decoder() -> None:
    dec = NmeaDecoder()
    assert dec.feed(RMC) is not None  # an RMC seen: from now on the GGA before each RMC only adds to it
    cases = [
        (dt.datetime(2024, 7, 1, 9, 15, 2, 340000, tzinfo=dt.UTC), 47.376887654, 8.541694321, 23.456, 271.3),
        (dt.datetime(2024, 7, 1, 9, 15, 3, tzinfo=dt.UTC), -33.865143219, -151.209900765, 0.004, 0.0),
        (dt.datetime(2024, 7, 1, 9, 15, 4, tzinfo=dt.UTC), 0.00000001, 179.99999999, 41.7, 359.99),
        (dt.datetime(2024, 7, 1, 9, 15, 5, tzinfo=dt.UTC), 59.999999999, 10.9999999999, 12.0, 5.0),
    ]
    for utc, lat, lon, speed, course in cases:
        assert dec.feed(gga_sentence(utc, lat, lon, ele_m=412.37, hdop=0.8)) is None  # RMC follows
        fix = dec.feed(rmc_sentence(utc, lat, lon, speed, course))
        assert fix is not None
        assert fix.utc == utc
        assert abs(fix.lat - lat) * EARTH_M_PER_DEG < 0.02
        assert abs(fix.lon - lon) * EARTH_M_PER_DEG * math.cos(math.radians(lat)) < 0.02
        assert fix.speed_mps == pytest.approx(speed, abs=0.01)
        assert fix.course_deg == pytest.approx(course, abs=0.01)
        assert fix.ele_m == pytest.approx(412.37, abs=0.01) and fix.hdop == pytest.approx(0.8)
    assert dec.counts.malformed == 0 and dec.counts.fixes == len(cases) + 1


def test_writers_leave_nan_fields_empty_and_round_time_across_midnight() -> None:
    utc = dt.datetime(2024, 12, 31, 23, 59, 59, 996000, tzinfo=dt.UTC)
    sentence = rmc_sentence(utc, 1.0, 2.0, math.nan, math.nan)
    msg = pynmea2.parse(sentence, check=True)
    assert msg.spd_over_grnd is None and msg.true_course is None
    assert msg.timestamp == dt.time(0, 0, tzinfo=dt.UTC) and msg.datestamp == dt.date(2025, 1, 1)
    gga_msg = pynmea2.parse(gga_sentence(utc, 1.0, 2.0), check=True)
    assert gga_msg.altitude is None and gga_msg.horizontal_dil == "" and gga_msg.num_sats == "08"
    fix = NmeaDecoder().feed(sentence)
    assert fix is not None and math.isnan(fix.speed_mps) and math.isnan(fix.course_deg)
    with pytest.raises(ValueError, match="timezone-aware"):
        rmc_sentence(dt.datetime(2024, 1, 1), 1.0, 2.0, 1.0, 1.0)


def test_gpsd_tpv_sky_and_no_fix() -> None:
    dec = GpsdDecoder()
    lines = [
        '{"class":"VERSION","release":"3.25","rev":"3.25","proto_major":3,"proto_minor":15}',
        '{"class":"DEVICES","devices":[{"class":"DEVICE","path":"/dev/ttyUSB0","driver":"u-blox"}]}',
        '{"class":"WATCH","enable":true,"json":true}',
        '{"class":"TPV","device":"/dev/ttyUSB0","mode":1,"time":"2024-05-01T08:00:00.000Z"}',
        '{"class":"SKY","device":"/dev/ttyUSB0","hdop":1.25,"satellites":[]}',
        '{"class":"TPV","device":"/dev/ttyUSB0","mode":3,"time":"2024-05-01T08:00:01.500Z",'
        '"lat":47.376887,"lon":8.541694,"altHAE":460.1,"altMSL":412.4,"speed":13.9,"track":271.3}',
        '{"class":"TPV","mode":2,"time":"2024-05-01T08:00:02Z","lat":47.3769,"lon":8.5418,"alt":410.0}',
        '{"class":"TPV","mode":3,"lat":47.3769}',  # a fix without time and longitude
        "{not json",
        "[1, 2]",
        "",
    ]
    fixes = feed_all(dec, lines)
    assert len(fixes) == 2
    fix = fixes[0]
    assert fix.utc == dt.datetime(2024, 5, 1, 8, 0, 1, 500000, tzinfo=dt.UTC)
    assert (fix.lat, fix.lon, fix.ele_m, fix.speed_mps, fix.course_deg) == (
        47.376887,
        8.541694,
        412.4,
        13.9,
        271.3,
    )
    assert fix.hdop == 1.25 and fix.source == "gpsd"
    assert fixes[1].ele_m == 410.0 and math.isnan(fixes[1].speed_mps)
    assert dec.counts == DecoderCounts(lines=10, sentences=7, malformed=3, ignored=4, no_fix=1, fixes=2)


def test_tpv_json_round_trips_through_the_gpsd_decoder() -> None:
    fix = Fix(
        dt.datetime(2024, 5, 1, 8, 0, 1, 250000, tzinfo=dt.UTC), 47.376887654, 8.541694321, 13.9, 271.3, 412.4
    )
    line = tpv_json(fix)
    assert json.loads(line)["mode"] == 3 and "\n" not in line
    back = GpsdDecoder().feed(line)
    assert back is not None and back.source == "gpsd" and math.isnan(back.hdop)
    got = (back.utc, back.lat, back.lon, back.speed_mps, back.course_deg, back.ele_m)
    assert got == (fix.utc, fix.lat, fix.lon, fix.speed_mps, fix.course_deg, fix.ele_m)
    two_d = json.loads(tpv_json(Fix(fix.utc, 1.0, 2.0)))
    assert two_d["mode"] == 2 and "speed" not in two_d and "altMSL" not in two_d


def test_make_decoder_and_watch_command() -> None:
    assert isinstance(make_decoder("nmea"), NmeaDecoder)
    assert isinstance(make_decoder("gpsd"), GpsdDecoder)
    with pytest.raises(ValueError):
        make_decoder("ubx")
    assert WATCH_COMMAND.startswith("?WATCH=") and WATCH_COMMAND.endswith("\n")
    assert json.loads(WATCH_COMMAND[len("?WATCH=") :]) == {"enable": True, "json": True}
