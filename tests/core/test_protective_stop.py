"""The emulated protective stop: the debounce, the load estimate's lag, and both limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from excavate.config.experiment import PStopLimits
from excavate.protective_stop import (
    ProtectiveStop,
    debounce_periods,
    load_estimates,
    over_limit,
)
from excavate.protective_stop import first_trip as batch_first_trip

PERIOD_S = 0.002
LIMITS = PStopLimits(force_n=60.0, torque_nm=10.0)


def first_trip(stop: ProtectiveStop, loads: list[np.ndarray]) -> int | None:
    """The period at which ``stop`` trips under ``loads`` (one wrench a period), or None."""
    for k, wrench in enumerate(loads):
        if stop.update(wrench, check=True):
            return k
    return None


def drag(force_x_n: float) -> np.ndarray:
    return np.array([-force_x_n, 0.0, 0.0, 0.0, 0.0, 0.0])


def spike(base_n: float, peak_n: float, start: int, periods: int, total: int) -> list[np.ndarray]:
    return [drag(peak_n if start <= k < start + periods else base_n) for k in range(total)]


def test_without_a_lag_the_debounce_decides():
    """10 ms debounce, 2 ms periods: an excess of 5 periods passes, the sixth trips."""
    stop = ProtectiveStop(LIMITS, 0.0, 0.01, PERIOD_S)
    assert first_trip(stop, spike(40.0, 61.0, 10, 5, 100)) is None
    stop.reset()
    assert first_trip(stop, spike(40.0, 61.0, 10, 6, 100)) == 15
    # without a lag the estimate is the wrench itself
    wrench = np.array([1.1, -2.3, 3.7, 0.1, 0.2, -0.3])
    stop.update(wrench, check=True)
    assert np.array_equal(stop.estimate, wrench)


def test_the_lag_lets_a_short_spike_pass_but_not_a_held_load():
    """20 ms lag: a 20 ms spike from 40 to 70 N passes (the instant reading trips on it); a load
    held at 65 N trips once the estimate has crossed 60 N and the debounce has run out."""
    lagged = ProtectiveStop(LIMITS, 0.02, 0.01, PERIOD_S)
    instant = ProtectiveStop(LIMITS, 0.0, 0.01, PERIOD_S)
    brief = spike(40.0, 70.0, 50, 10, 300)
    assert first_trip(instant, brief) is not None
    assert first_trip(lagged, brief) is None
    assert lagged.estimate[0] == pytest.approx(-40.0, abs=0.5)  # back near the base load

    lagged.reset()
    k = first_trip(lagged, [drag(65.0)] * 300)
    # after the update of period k the estimate is 65 (1 - exp(-(k + 1) 2 ms / 20 ms)): above
    # 60 N from the period at which (k + 1) 2 ms passes 20 ms * ln 13 = 51.3 ms, then the sixth
    # period over the limit trips
    first_over = math.ceil(0.02 * math.log(13.0) / PERIOD_S) - 1
    assert k == first_over + 5


def test_the_torque_limit_trips_as_the_force_limit_does():
    stop = ProtectiveStop(LIMITS, 0.0, 0.01, PERIOD_S)
    twist = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 10.5])
    assert first_trip(stop, [twist] * 20) == 5


def test_disarmed_it_follows_the_load_but_never_trips_and_clear_keeps_the_estimate():
    stop = ProtectiveStop(LIMITS, 0.02, 0.01, PERIOD_S)
    for _ in range(200):
        assert not stop.update(drag(80.0), check=False)
    assert stop.estimate[0] == pytest.approx(-80.0, rel=1e-3)
    # armed under a held 80 N load (the estimate already there): the debounce alone remains
    assert first_trip(stop, [drag(80.0)] * 20) == 5
    stop.clear()
    assert not stop.tripped
    assert stop.estimate[0] == pytest.approx(-80.0, rel=1e-3)
    stop.reset()
    assert not stop.tripped and np.all(stop.estimate == 0.0)


def test_negative_times_are_refused():
    with pytest.raises(ValueError):
        ProtectiveStop(LIMITS, -0.01, 0.01, PERIOD_S)
    with pytest.raises(ValueError):
        ProtectiveStop(LIMITS, 0.02, 0.01, 0.0)


@pytest.mark.parametrize("tau_s", [0.0, 0.02, 0.15])
def test_the_whole_series_form_gives_the_step_form_estimate_and_trip(tau_s):
    """The recorded-series functions (used to fit a real arm's stops) are the same stop."""
    rng = np.random.default_rng(3)
    # a load that wanders about 45 N, with two pulses past the limit (20 ms and 200 ms)
    loads = np.zeros((600, 6))
    loads[:, 0] = 45.0 + rng.normal(0.0, 6.0, 600)
    loads[:, 5] = rng.normal(0.0, 1.0, 600)
    loads[150:160, 0] += 40.0
    loads[400:500, 0] += 40.0
    stop = ProtectiveStop(LIMITS, tau_s, 0.01, PERIOD_S)
    stepwise = []
    for wrench in loads:
        stop.update(wrench, check=False)
        stepwise.append(stop.estimate.copy())
    estimates = load_estimates(loads, tau_s, PERIOD_S)
    np.testing.assert_allclose(estimates, np.array(stepwise), rtol=0, atol=1e-9)
    stop.reset()
    expected = first_trip(stop, list(loads))
    over = over_limit(estimates, LIMITS.force_n, LIMITS.torque_nm)
    got = batch_first_trip(over, debounce_periods(0.01, PERIOD_S))
    assert got == expected
    assert got is not None  # the 200 ms pulse trips every one of these estimates


def test_the_series_trip_needs_a_whole_run_past_the_limit():
    over = np.array([0, 1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 0], dtype=bool)
    assert batch_first_trip(over, 5) == 12  # the first run has 5 periods, the second 6
    assert batch_first_trip(over[:12], 5) is None
    assert batch_first_trip(over, 0) == 1


def test_the_series_form_re_arms_as_the_step_form_does_after_a_clear():
    """A fit re-arms the stop at each unlock: the estimate carries on, the debounce restarts.
    The step form cleared at period 100 and the series form judged from period 100 agree."""
    loads = [drag(90.0)] * 300
    stop = ProtectiveStop(LIMITS, 0.05, 0.01, PERIOD_S)
    for wrench in loads[:100]:
        stop.update(wrench, check=False)
    stop.clear()
    expected = first_trip(stop, loads[100:])
    assert expected == 5  # the estimate is already past 60 N: the debounce alone
    estimates = load_estimates(np.array(loads), 0.05, PERIOD_S)
    got = batch_first_trip(over_limit(estimates, 60.0)[100:], debounce_periods(0.01, PERIOD_S))
    assert got == expected


def test_the_force_alone_can_be_judged():
    twist = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 12.0], [0.0, 0.0, 61.0, 0.0, 0.0, 0.0]])
    assert over_limit(twist, 60.0, 10.0).tolist() == [True, True]
    assert over_limit(twist, 60.0).tolist() == [False, True]
