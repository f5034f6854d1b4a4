"""curveguard on the bike: real sensor streams in, the warning out by sound, a status line and a
local dashboard (``curveguard live``); a recorded ride replayed through the same sockets (tornado,
pyserial and pynmea2 imported on first use)."""

from typing import TYPE_CHECKING

from curveguard._lazy import lazy_exports

if TYPE_CHECKING:  # what mypy and editors see; at run time each is imported on first use
    from curveguard.live.dashboard import Dashboard as Dashboard
    from curveguard.live.engine import LiveEngine as LiveEngine
    from curveguard.live.frames import LiveFrame as LiveFrame
    from curveguard.live.frames import LiveOptions as LiveOptions
    from curveguard.live.nmea import Fix as Fix
    from curveguard.live.replay import ReplayServer as ReplayServer
    from curveguard.live.run import LiveConfig as LiveConfig
    from curveguard.live.run import LiveSummary as LiveSummary
    from curveguard.live.run import run_live as run_live
    from curveguard.live.transport import LineSource as LineSource
    from curveguard.live.transport import parse_source as parse_source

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
