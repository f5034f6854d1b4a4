"""curveguard on the bike: real sensor streams in, the warning out by sound, a status line and a
local dashboard (``curveguard live``); a recorded ride replayed through the same sockets (tornado,
pyserial and pynmea2 imported on first use)."""

from curveguard._lazy import lazy_exports

_WHERE = {
    "Dashboard": "dashboard",
    "Fix": "nmea",
    "LineSource": "transport",
    "LiveConfig": "run",
    "LiveEngine": "engine",
    "LiveFrame": "frames",
    "LiveOptions": "frames",
    "LiveSummary": "run",
    "ReplayServer": "replay",
    "parse_source": "transport",
    "run_live": "run",
}
__all__ = sorted(_WHERE)
__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
