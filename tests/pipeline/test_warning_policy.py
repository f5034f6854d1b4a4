"""The shown warning level: rises at once, clears after a hold, refractory against alarm fatigue."""

from __future__ import annotations

import pytest

from curveguard.errors import InputError
from curveguard.planning.warning import Level, WarningPolicy, WarningState

D, C, S = Level.DANGER, Level.CAUTION, Level.SAFE


def run(policy: WarningPolicy, raws: list[Level], dt: float = 0.1, speed: float = 20.0) -> list[str]:
    w = WarningState(policy)
    return [str(w.update(k * dt, r, speed)) for k, r in enumerate(raws)]


def test_rises_at_once_and_clears_after_the_hold() -> None:
    shown = run(WarningPolicy(confirm_s=0.0, clear_after_s=0.3), [S, D, S, S, S, S, S])
    assert shown == ["safe", "danger", "danger", "danger", "danger", "safe", "safe"]


def test_a_flicker_shorter_than_the_hold_does_not_clear() -> None:
    shown = run(WarningPolicy(confirm_s=0.0, clear_after_s=0.3), [D, S, S, D, S, S, S, S])
    assert shown[:5] == ["danger"] * 5 and shown[-1] == "safe"


def test_refractory_turns_a_quick_second_danger_into_caution() -> None:
    raws = [D, S, S, S] + [S] * 5 + [D]
    assert run(WarningPolicy(confirm_s=0.0, clear_after_s=0.2, refractory_s=2.0), raws)[-1] == "caution"
    assert run(WarningPolicy(confirm_s=0.0, clear_after_s=0.2, refractory_s=0.0), raws)[-1] == "danger"


def test_no_warning_when_stopped_and_bad_policy_refused() -> None:
    assert run(WarningPolicy(), [D, D], speed=1.0) == ["safe", "safe"]
    with pytest.raises(InputError, match="clear_after_s"):
        WarningPolicy(clear_after_s=-1.0)


def test_a_single_frame_does_not_raise_an_alarm() -> None:
    policy = WarningPolicy(confirm_s=0.25, clear_after_s=0.3)
    assert run(policy, [S, D, S, S]) == ["safe"] * 4
    # Frames 0.1 s apart: asked for from t = 0.1, shown once held 0.25 s, at t = 0.4.
    assert run(policy, [S, D, D, D, D]) == ["safe"] * 4 + ["danger"]
    assert run(policy, [S, D, C, C, C]) == ["safe"] * 4 + ["caution"]
