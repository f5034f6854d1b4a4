"""A minimal MP4 (ISO/IEC 14496-12) writer for tests: a timed-metadata track holding GPMF samples,
laid out as GoPro cameras do (handler 'meta' named "GoPro MET", sample entry 'gpmd', one sample per
second), and, for a whole GoPro clip, an H.264 video track beside it (sample entry 'avc1' with its
'avcC', ISO/IEC 14496-15). Written from the box definitions of the standards, so the reader is
tested against the container format itself, not against another program's output (PyAV cannot
write a data track into an MP4)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

IDENTITY = struct.pack(">9I", 0x10000, 0, 0, 0, 0x10000, 0, 0, 0, 0x40000000)


def box(kind: bytes, *payload: bytes) -> bytes:
    body = b"".join(payload)
    return struct.pack(">I", 8 + len(body)) + kind + body


def full(kind: bytes, version: int, flags: int, *payload: bytes) -> bytes:
    return box(kind, struct.pack(">I", (version << 24) | flags), *payload)


@dataclass
class Track:
    handler: bytes
    """``vide`` or ``meta``."""
    name: bytes
    entry: bytes
    """The sample entry box."""
    samples: list[bytes]
    delta_ms: int
    """Each sample's duration, ms (the media timescale is 1000)."""
    width: int = 0
    height: int = 0
    sync: list[int] | None = None
    """1-based numbers of the key frames (None: every sample is one)."""


def _trak(track_id: int, t: Track, offsets: list[int], movie_ms: int) -> bytes:
    n = len(t.samples)
    parts = [
        full(b"stsd", 0, 0, struct.pack(">I", 1), t.entry),
        full(b"stts", 0, 0, struct.pack(">III", 1, n, t.delta_ms)),
    ]
    if t.sync is not None:
        parts.append(
            full(
                b"stss", 0, 0, struct.pack(">I", len(t.sync)), b"".join(struct.pack(">I", k) for k in t.sync)
            )
        )
    parts += [
        full(b"stsc", 0, 0, struct.pack(">IIII", 1, 1, 1, 1)),  # one sample a chunk
        full(b"stsz", 0, 0, struct.pack(">II", 0, n), b"".join(struct.pack(">I", len(x)) for x in t.samples)),
        full(b"stco", 0, 0, struct.pack(">I", n), b"".join(struct.pack(">I", o) for o in offsets)),
    ]
    dinf = box(b"dinf", full(b"dref", 0, 0, struct.pack(">I", 1), full(b"url ", 0, 1)))
    header = full(b"vmhd", 0, 1, b"\0" * 8) if t.handler == b"vide" else full(b"nmhd", 0, 0)
    minf = box(b"minf", header, dinf, box(b"stbl", *parts))
    hdlr = full(b"hdlr", 0, 0, struct.pack(">I", 0), t.handler, b"\0" * 12, t.name + b"\0")
    mdhd = full(b"mdhd", 0, 0, struct.pack(">IIIIHH", 0, 0, 1000, n * t.delta_ms, 0x55C4, 0))
    size = struct.pack(">II", t.width << 16, t.height << 16)  # 16.16 fixed point
    tkhd = full(b"tkhd", 0, 3, struct.pack(">IIIII", 0, 0, track_id, 0, movie_ms), b"\0" * 8,
                struct.pack(">hhhH", 0, 0, 0, 0), IDENTITY, size)  # fmt: skip
    return box(b"trak", tkhd, box(b"mdia", mdhd, hdlr, minf))


def mp4(tracks: list[Track]) -> bytes:
    """The tracks in one MP4: every sample its own chunk, the tracks' samples one after the other."""
    movie_ms = max(len(t.samples) * t.delta_ms for t in tracks)

    def moov(offsets: list[list[int]]) -> bytes:
        mvhd = full(b"mvhd", 0, 0, struct.pack(">IIIIIH", 0, 0, 1000, movie_ms, 0x10000, 0x100), b"\0" * 10,
                    IDENTITY, b"\0" * 24, struct.pack(">I", len(tracks) + 1))  # fmt: skip
        return box(
            b"moov",
            mvhd,
            *(_trak(k + 1, t, o, movie_ms) for k, (t, o) in enumerate(zip(tracks, offsets, strict=True))),
        )

    ftyp = box(b"ftyp", b"mp41", struct.pack(">I", 0), b"mp41isom")
    pos = len(ftyp) + len(moov([[0] * len(t.samples) for t in tracks])) + 8  # offsets do not change its size
    offsets = []
    for t in tracks:
        offsets.append([])
        for x in t.samples:
            offsets[-1].append(pos)
            pos += len(x)
    return ftyp + moov(offsets) + box(b"mdat", *(x for t in tracks for x in t.samples))


def _gpmf_track(samples: list[bytes], sample_ms: int) -> Track:
    entry = box(b"gpmd", b"\0" * 6, struct.pack(">HI", 1, 0))
    return Track(b"meta", b"GoPro MET", entry, samples, sample_ms)


def gpmf_mp4(samples: list[bytes], sample_ms: int = 1000) -> bytes:
    """An MP4 holding only a GPMF track, a sample every ``sample_ms``."""
    return mp4([_gpmf_track(samples, sample_ms)])


def gopro_mp4(video: Path, gpmf: list[bytes]) -> bytes:
    """A GoPro clip: the frames of ``video`` (re-encoded as H.264 without B-frames, so that no
    composition offsets are needed) and the GPMF payloads, one a second, both from the clock's 0."""
    import tempfile

    import av

    with av.open(str(video)) as src:
        stream = src.streams.video[0]
        fps = float(stream.average_rate)
        frames = [f.to_ndarray(format="rgb24") for f in src.decode(video=0)]
    with tempfile.TemporaryDirectory() as tmp:
        plain = Path(tmp) / "plain.mp4"
        with av.open(str(plain), "w", format="mp4") as out:
            enc = out.add_stream("libx264", rate=round(fps), options={"bf": "0"})
            enc.height, enc.width = frames[0].shape[:2]
            enc.pix_fmt = "yuv420p"
            for img in frames:
                for pkt in enc.encode(av.VideoFrame.from_ndarray(img, format="rgb24")):
                    out.mux(pkt)
            for pkt in enc.encode(None):
                out.mux(pkt)
        with av.open(str(plain)) as back:
            vs = back.streams.video[0]
            avcc, width, height = (
                bytes(vs.codec_context.extradata),
                vs.codec_context.width,
                vs.codec_context.height,
            )
            packets = [(bytes(p), p.is_keyframe) for p in back.demux(vs) if p.size]
    entry = box(b"avc1", b"\0" * 6, struct.pack(">H", 1), b"\0" * 16, struct.pack(">HH", width, height),
                struct.pack(">III", 0x00480000, 0x00480000, 0), struct.pack(">H", 1), b"\0" * 32,
                struct.pack(">Hh", 0x18, -1), box(b"avcC", avcc))  # fmt: skip
    sync = [k + 1 for k, (_, key) in enumerate(packets) if key]
    video_track = Track(
        b"vide", b"GoPro AVC", entry, [p for p, _ in packets], round(1000 / fps), width, height, sync
    )
    return mp4([video_track, _gpmf_track(gpmf, 1000)])
