"""How per-plan levels become the warning the rider sees: confirmed before it rises, held before it
clears, a refractory time against alarm fatigue, and no warning below a minimum speed."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from curveguard.errors import InputError
from curveguard.warning.levels import UNKNOWN, Level


@dataclass(frozen=True)
class WarningPolicy:
    """How per-frame plan levels become the warning the rider sees."""

    confirm_s: float = 0.3
    """A higher level is shown once the plans have asked for it this long, s (>= 0): a single
    frame's plan does not raise an alarm."""
    clear_after_s: float = 0.5
    """A level drops only after the plans have stayed below it this long, s (>= 0); it rises at once.
    The warning thus clears as soon as the rider has slowed enough, with no flicker."""
    refractory_s: float = 4.0
    """Against alarm fatigue: after a danger warning clears, a new one within this many seconds is
    shown as caution (0: off, every danger is shown): a danger that flickers off and on again on the
    approach to one curve is shown once. Chosen on the tuning rides of
    ``benchmarks/eval_warnings.py`` by ``benchmarks/tune_warnings.py``'s rule (the least nuisance
    among the configurations that give up no approach warned in time; BENCHMARKS.md "Warnings"):
    the danger onsets away from every dangerous approach fall from 184 to 145 per 100 km, 92 of 96
    approaches warned in time either way. Longer times, and a higher minimum speed, cost
    approaches."""
    min_speed_mps: float = 20.0 / 3.6
    """Below this speed no warning is raised, m/s (>= 0; 20 km/h). That slowly a bike stops within
    a few metres, and in the tight junction turns taken at such speeds a 2–3 m GPS error spans the
    whole turn, so its place on the route, and the plan, are at their least sure. 25, 30 or 40 km/h
    remove nuisance dangers but cost approaches warned in time on the tuning rides
    (``benchmarks/tune_warnings.py``)."""

    def __post_init__(self) -> None:
        for name in ("confirm_s", "clear_after_s", "refractory_s", "min_speed_mps"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value >= 0):
                raise InputError(f"WarningPolicy.{name} must be a number >= 0, got {value!r}")


class WarningState:
    """The shown level over time, from the raw plan levels, by a :class:`WarningPolicy`.

    >>> w = WarningState(WarningPolicy(confirm_s=0.0, clear_after_s=0.5))
    >>> raws = [(0.0, Level.DANGER), (0.2, Level.SAFE), (0.8, Level.SAFE)]
    >>> [str(w.update(t, lvl, 20.0)) for t, lvl in raws]
    ['danger', 'danger', 'safe']
    """

    def __init__(self, policy: WarningPolicy = WarningPolicy()) -> None:
        self.policy = policy
        self.level = Level.SAFE
        self._below_since: float | None = None
        self._above_since: dict[Level, float] = {}
        self._danger_cleared_at = -np.inf

    def unjudged(self) -> str:
        """What a frame that could not be judged shows: the warning already shown, or
        :data:`~curveguard.warning.levels.UNKNOWN` where that was safe (never safe). The state is
        left as it was."""
        return UNKNOWN if self.level == Level.SAFE else str(self.level)

    def update(self, time_s: float, raw: Level, speed_mps: float, hold: bool = False) -> Level:
        """The shown level after a frame whose plan asks for ``raw`` at ``speed_mps``; ``hold``: a
        danger shown is kept whatever ``raw`` says (``warning.rule.holds_danger``), except below the
        minimum speed, where nothing is warned."""
        order = list(Level)
        if speed_mps < self.policy.min_speed_mps:
            raw = Level.SAFE
        elif hold and self.level == Level.DANGER:
            raw = Level.DANGER
        quick_repeat = time_s - self._danger_cleared_at < self.policy.refractory_s
        if raw == Level.DANGER and self.level != Level.DANGER and quick_repeat:
            raw = Level.CAUTION
        for lvl in order:  # since when the plans have asked for at least each level
            if order.index(raw) >= order.index(lvl):
                self._above_since.setdefault(lvl, time_s)
            else:
                self._above_since.pop(lvl, None)
        if order.index(raw) > order.index(self.level):
            held = [
                lvl
                for lvl in order[1:]
                if time_s - self._above_since.get(lvl, np.inf) >= self.policy.confirm_s
            ]
            confirmed = [Level.SAFE, *held]
            if order.index(confirmed[-1]) > order.index(self.level):
                self.level, self._below_since = confirmed[-1], None
            return self.level
        if raw == self.level:
            self._below_since = None
            return self.level
        if self._below_since is None:
            self._below_since = time_s
        if time_s - self._below_since >= self.policy.clear_after_s:
            if self.level == Level.DANGER:
                self._danger_cleared_at = time_s
            self.level, self._below_since = raw, None
        return self.level
