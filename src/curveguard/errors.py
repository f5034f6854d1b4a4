"""One hierarchy of user-facing errors.

Every error a user can cause (a bad file, an impossible start state, a road that makes no sense) is a
:class:`CurveguardError`. Its message is one line that says what is wrong and, where it helps, what to
do; the command line prints exactly that line and exits with the error's ``exit_code``. Programming
errors stay ordinary Python exceptions.
"""

from __future__ import annotations


class CurveguardError(Exception):
    """Base of every error curveguard reports to a user (one line, non-zero exit)."""

    exit_code: int = 1

    def __init__(self, message: str) -> None:
        # A one-line message: collapse any newline a caller let through.
        super().__init__(" ".join(str(message).split()))


class InputError(CurveguardError):
    """Input data that cannot be used: malformed, missing fields, out of range."""

    exit_code = 2


class ScenarioError(InputError):
    """A planning scenario (DESIGN §4 JSON) that is malformed or inconsistent."""


class RoadProfileError(InputError):
    """Road arrays that are not finite, not aligned, or physically impossible."""


class StartStateError(InputError):
    """A start state outside the domain the motorcycle model is valid in."""


class SolverError(CurveguardError):
    """The optimisation could not be set up or run (not: it ran and did not converge)."""

    exit_code = 3


class MapError(InputError):
    """A map file that cannot be read or holds no drivable road."""


class NoRouteError(InputError):
    """No drivable path joins the requested points."""


class DemError(InputError):
    """An elevation model that cannot be read or does not cover the road."""


class GpsError(InputError):
    """A GPS file that cannot be read, or holds no usable fix."""


class GpmfError(GpsError):
    """GoPro telemetry that is not a readable GPMF stream."""


class ImuError(InputError):
    """An accelerometer file (``imu.csv``) that cannot be read or holds no usable sample."""


class MatchError(InputError):
    """A GPS trace that cannot be matched to the map (off the map, too few fixes)."""


class VideoError(InputError):
    """A video that cannot be opened, has no video stream, or holds no frames."""


class RideError(InputError):
    """A ride folder that lacks a video or GPS file, or has a malformed ride.toml."""


class OutputError(InputError):
    """An output folder or file that cannot be used: a file where a folder is wanted, no write
    permission, in use by another run, or an output that would replace an input."""


class CoverageError(InputError):
    """A ride most of which could not be judged, where the run was asked to be strict about it."""


class RigError(InputError):
    """Rig videos that cannot be read or aligned, or contradictory options."""


class ModelError(InputError):
    """A model name, checkpoint or weight file is unknown, missing or unreadable."""


class ManifestError(InputError):
    """A learning dataset's manifest is missing, unreadable or malformed."""


class LiveError(InputError):
    """A live source or output that cannot be opened or served (a bad address, a port in use)."""
