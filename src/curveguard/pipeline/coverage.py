"""How much of a ride was judged: the share of the ride (its video and its GPS together) whose frames
got a level, and one line per problem that left the rest unknown (a video that breaks off, a GPS
that starts late or stops early, a video shorter than the GPS, gaps in the GPS, plans not judged).

The terminal summary and the report both say it, so that "0 warnings" over a ride that was mostly
not judged never reads as a safe ride.

>>> c = ride_coverage((0.0, 100.0), (0.0, 30.0), np.array(["safe"] * 200 + ["unknown"] * 100), 0.1)
>>> round(c.judged_share, 2), round(c.unknown_share, 2), c.mostly_unknown
(0.2, 0.8, True)
>>> print(*c.problems)
the GPS covers only 0–30 s of the video's 0–100 s
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from curveguard.warning import UNKNOWN

MOSTLY_UNKNOWN = 0.5
"""A ride is "mostly unknown" where more than this share of it was not judged."""
SPAN_SLACK_S = 2.0
"""Video and GPS spans that differ by less than this at either end are taken as the same, s."""


@dataclass(frozen=True)
class Coverage:
    """The share of a ride judged, and why the rest was not."""

    ride_s: float
    """The ride's length: from the first to the last moment its video or its GPS covers, s."""
    analysed_s: float
    """Video time that went through the analysis (frames × the frame period), s."""
    judged_s: float
    """Time whose frames got a level (safe, caution, danger; not unknown), s."""
    problems: tuple[str, ...] = ()
    """One line per cause of the rest."""

    @property
    def judged_share(self) -> float:
        """Judged time over the ride's length, 0 … 1."""
        return min(self.judged_s / self.ride_s, 1.0) if self.ride_s > 0 else 0.0

    @property
    def unknown_share(self) -> float:
        return 1.0 - self.judged_share

    @property
    def mostly_unknown(self) -> bool:
        return self.unknown_share > MOSTLY_UNKNOWN

    def line(self) -> str:
        """One line: how much of the ride was analysed and judged."""
        return (
            f"judged {100 * self.judged_share:.0f} % of the ride, unknown {100 * self.unknown_share:.0f} % "
            f"({self.analysed_s:.0f} s analysed of {self.ride_s:.0f} s)"
        )


def ride_coverage(
    video_s: tuple[float, float],
    gps_s: tuple[float, float],
    levels: NDArray[np.str_],
    frame_period_s: float,
    notes: tuple[str, ...] = (),
) -> Coverage:
    """The coverage of a ride from its video's and GPS's spans (start, end) on the video's clock, s,
    the level of each analysed frame and the frame period, s; ``notes``: problems already found
    (a broken video, GPS gaps, plans not judged), listed first."""
    start, end = min(video_s[0], gps_s[0]), max(video_s[1], gps_s[1])
    analysed = levels.size * frame_period_s
    judged = int(np.count_nonzero(levels != UNKNOWN)) * frame_period_s
    problems = list(notes)
    if gps_s[0] > video_s[0] + SPAN_SLACK_S or gps_s[1] < video_s[1] - SPAN_SLACK_S:
        problems.append(
            f"the GPS covers only {max(gps_s[0], video_s[0]):.0f}–{min(gps_s[1], video_s[1]):.0f} s "
            f"of the video's {video_s[0]:.0f}–{video_s[1]:.0f} s"
        )
    outside = max(video_s[0] - gps_s[0], 0.0) + max(gps_s[1] - video_s[1], 0.0)
    if outside > SPAN_SLACK_S:
        problems.append(f"{outside:.0f} s of the GPS track lie outside the video and were not analysed")
    return Coverage(end - start, analysed, judged, tuple(problems))
