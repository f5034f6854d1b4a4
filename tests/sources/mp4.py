"""A minimal MP4 (ISO/IEC 14496-12) writer for tests: one timed-metadata track holding GPMF samples,
laid out as GoPro cameras do (handler 'meta' named "GoPro MET", sample entry 'gpmd', one sample per
second). Written from the box definitions of the standard, so the reader is tested against the
container format itself, not against another program's output."""

from __future__ import annotations

import struct

IDENTITY = struct.pack(">9I", 0x10000, 0, 0, 0, 0x10000, 0, 0, 0, 0x40000000)


def box(kind: bytes, *payload: bytes) -> bytes:
    body = b"".join(payload)
    return struct.pack(">I", 8 + len(body)) + kind + body


def full(kind: bytes, version: int, flags: int, *payload: bytes) -> bytes:
    return box(kind, struct.pack(">I", (version << 24) | flags), *payload)


def gpmf_mp4(samples: list[bytes], sample_ms: int = 1000) -> bytes:
    n = len(samples)
    duration = n * sample_ms
    stsd = full(b"stsd", 0, 0, struct.pack(">I", 1), box(b"gpmd", b"\0" * 6, struct.pack(">HI", 1, 0)))
    stts = full(b"stts", 0, 0, struct.pack(">III", 1, n, sample_ms))
    stsc = full(b"stsc", 0, 0, struct.pack(">IIII", 1, 1, 1, 1))
    stsz = full(b"stsz", 0, 0, struct.pack(">II", 0, n), b"".join(struct.pack(">I", len(s)) for s in samples))

    def moov(offsets: list[int]) -> bytes:
        stco = full(b"stco", 0, 0, struct.pack(">I", n), b"".join(struct.pack(">I", o) for o in offsets))
        stbl = box(b"stbl", stsd, stts, stsc, stsz, stco)
        dinf = box(b"dinf", full(b"dref", 0, 0, struct.pack(">I", 1), full(b"url ", 0, 1)))
        minf = box(b"minf", full(b"nmhd", 0, 0), dinf, stbl)
        hdlr = full(b"hdlr", 0, 0, struct.pack(">I", 0), b"meta", b"\0" * 12, b"GoPro MET\0")
        mdhd = full(b"mdhd", 0, 0, struct.pack(">IIIIHH", 0, 0, 1000, duration, 0x55C4, 0))
        tkhd = full(b"tkhd", 0, 3, struct.pack(">IIIII", 0, 0, 1, 0, duration), b"\0" * 8,
                    struct.pack(">hhhH", 0, 0, 0, 0), IDENTITY, struct.pack(">II", 0, 0))  # fmt: skip
        trak = box(b"trak", tkhd, box(b"mdia", mdhd, hdlr, minf))
        mvhd = full(b"mvhd", 0, 0, struct.pack(">IIIIIH", 0, 0, 1000, duration, 0x10000, 0x100), b"\0" * 10,
                    IDENTITY, b"\0" * 24, struct.pack(">I", 2))  # fmt: skip
        return box(b"moov", mvhd, trak)

    ftyp = box(b"ftyp", b"mp41", struct.pack(">I", 0), b"mp41isom")
    head = len(ftyp) + len(moov([0] * n)) + 8  # the offsets do not change the size of moov
    offsets, pos = [], head
    for s in samples:
        offsets.append(pos)
        pos += len(s)
    return ftyp + moov(offsets) + box(b"mdat", *samples)
