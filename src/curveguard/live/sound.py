"""The warning said by sound: a short tone of its own for caution, danger and a lost GPS, once per
onset (the level shown has already passed the warning policy's confirm, clear and refractory
rules, :mod:`curveguard.warning.policy`).

Played through the system's audio by the first player found on the PATH — ``paplay``
(PulseAudio/PipeWire), ``pw-play``, ``aplay`` (ALSA), ``afplay`` (macOS) — each tone a WAV file
written once at start; where none is found (or ``mode="bell"``), the terminal bell (BEL on the
terminal) is the fallback, one per onset. A tone never blocks the loop: the player runs as its own
process. Written with the standard library's ``wave`` rather than an audio package: three short
sine tones, and a board's own player plays them.
"""

from __future__ import annotations

import io
import math
import shutil
import subprocess
import sys
import tempfile
import wave
from pathlib import Path
from typing import TextIO

import numpy as np

from curveguard.errors import LiveError
from curveguard.warning import UNKNOWN, Level

MODES = ("auto", "bell", "off")
PLAYERS = (("paplay",), ("pw-play",), ("aplay", "-q"), ("afplay",))
TONES = {
    str(Level.CAUTION): (880.0, 2, 0.12),
    str(Level.DANGER): (1320.0, 3, 0.08),
    UNKNOWN: (440.0, 1, 0.40),
}
"""Level → (pitch Hz, beeps, beep length s): caution two mid beeps, danger three quick high ones,
a lost GPS one long low one."""
SAMPLE_RATE_HZ = 22050


def tone_wav(pitch_hz: float, beeps: int, beep_s: float, rate_hz: int = SAMPLE_RATE_HZ) -> bytes:
    """A WAV file (16-bit mono) of ``beeps`` sine beeps of ``beep_s`` seconds, each followed by as
    long a pause, with 5 ms ramps against clicks.

    >>> data = tone_wav(880.0, 2, 0.1)
    >>> data[:4], len(data) > 2 * 0.2 * SAMPLE_RATE_HZ * 2
    (b'RIFF', True)
    """
    n = int(beep_s * rate_hz)
    t = np.arange(n) / rate_hz
    ramp = np.minimum(1.0, np.minimum(t, t[::-1]) / 0.005)
    beep = 0.6 * np.sin(2 * math.pi * pitch_hz * t) * ramp
    signal = np.concatenate([np.concatenate([beep, np.zeros(n)]) for _ in range(beeps)])
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate_hz)
        w.writeframes((signal * 32767).astype("<i2").tobytes())
    return buf.getvalue()


def onset(previous: str, level: str, previous_status: str, status: str, lost: str) -> str | None:
    """The tone an update calls for, if any: a rise to caution or to danger, or the GPS becoming
    lost (``status == lost``); nothing on a fall, on the level holding, or on unknown at start.

    >>> onset("safe", "caution", "", "", "GPS lost"), onset("caution", "danger", "", "", "GPS lost")
    ('caution', 'danger')
    >>> onset("danger", "caution", "", "", "GPS lost"), onset("unknown", "safe", "", "", "GPS lost")
    (None, None)
    >>> onset("safe", "unknown", "optimal", "GPS lost", "GPS lost")
    'unknown'
    """
    if status == lost and previous_status != lost:
        return UNKNOWN
    rank = {str(Level.SAFE): 0, UNKNOWN: 0, str(Level.CAUTION): 1, str(Level.DANGER): 2}
    if rank.get(level, 0) > rank.get(previous, 0):
        return level
    return None


class Sound:
    """Plays the tones (module docstring). ``mode``: ``auto`` (a player, else the bell), ``bell``
    or ``off``."""

    def __init__(self, mode: str = "auto", terminal: TextIO | None = None) -> None:
        if mode not in MODES:
            raise LiveError(f"--sound {mode!r}: use one of {', '.join(MODES)}")
        self.mode, self.terminal = mode, terminal if terminal is not None else sys.stderr
        self.player = next((p for p in PLAYERS if shutil.which(p[0])), None) if mode == "auto" else None
        self._dir: tempfile.TemporaryDirectory[str] | None = None
        self._files: dict[str, Path] = {}
        self._procs: list[subprocess.Popen[bytes]] = []
        self.played: list[str] = []
        """The tones asked for, in order (what a test or the summary reads)."""
        if self.player is not None:
            self._dir = tempfile.TemporaryDirectory(prefix="curveguard-tones-")
            for name, (pitch, beeps, length) in TONES.items():
                path = Path(self._dir.name) / f"{name}.wav"
                path.write_bytes(tone_wav(pitch, beeps, length))
                self._files[name] = path

    @property
    def how(self) -> str:
        """How tones are played, in words."""
        if self.mode == "off":
            return "off"
        return self.player[0] if self.player is not None else "the terminal bell"

    def say(self, tone: str) -> None:
        """Play one tone (a key of :data:`TONES`), without waiting for it."""
        self.played.append(tone)
        if self.mode == "off":
            return
        self._procs = [p for p in self._procs if p.poll() is None]
        if self.player is not None and tone in self._files:
            try:
                cmd = [*self.player, str(self._files[tone])]
                self._procs.append(
                    subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                )
                return
            except OSError:
                self.player = None  # the player went away: the bell from now on
        beeps = TONES.get(tone, (0.0, 1, 0.0))[1]
        self.terminal.write("\a" * beeps)
        self.terminal.flush()

    def close(self) -> None:
        for p in self._procs:
            try:
                p.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        self._procs.clear()
        if self._dir is not None:
            self._dir.cleanup()
            self._dir = None
