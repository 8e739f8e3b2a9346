"""slidingmode.metrics on signals with known answers."""
import numpy as np
import pytest

from slidingmode.metrics import (chattering_energy, decay_time, energy, energy_ratio,
                                 log_decrement_damping, psd_reduction_db, reaching_time,
                                 reduction_percent, rms, step_info, total_variation)

t = np.arange(0, 20, 1e-3)


def test_step_info_first_order():
    y = 1 - np.exp(-t)
    si = step_info(t, y, setpoint=1.0)
    assert si.rise_time == pytest.approx(np.log(9), abs=2e-3)
    assert si.settling_time == pytest.approx(-np.log(0.05), abs=2e-3)
    assert si.overshoot == 0
    with pytest.raises(ValueError, match="step size"):
        step_info(t, np.zeros_like(t), setpoint=0.0)


def test_energy_and_ratio():
    x = np.ones(1000)
    assert energy(x, 1e-3) == pytest.approx(1.0)
    assert energy_ratio(0.5 * x, x, 1e-3) == pytest.approx(50.0)
    assert reduction_percent(25.0, 100.0) == 75.0
    assert rms(np.array([3.0, -3.0])) == 3.0
    with pytest.raises(ValueError, match="NaN"):
        energy(np.array([np.nan]), 1.0)


def test_total_variation_and_chattering():
    u = np.sign(np.sin(2 * np.pi * 10 * t))      # 20 switches of size 2 per second
    assert total_variation(u, t) == pytest.approx(40.0, rel=0.01)
    x = 1.0 + 0.01 * np.sin(2 * np.pi * 50 * t)
    assert chattering_energy(t, x, 10.0, detrend="mean") == pytest.approx(
        0.01 / np.sqrt(2) * np.sqrt(10.0), rel=0.01)
    s = np.exp(-t)
    assert reaching_time(t, s, 0.01) == pytest.approx(-np.log(0.01), abs=2e-3)


def test_total_variation_of_a_batch_is_each_runs():
    """A batch (R, N, c) gives every run its single-run value, and both the numpy sum of
    |diff| to round-off (the compiled sum runs in four partial sums), for lengths that leave
    0..3 samples over."""
    rng = np.random.default_rng(4)
    for N in (2, 5, 6, 7, 8, 1001):
        u = rng.normal(size=(3, N, 2))
        tt = np.arange(N) * 1e-3
        tv = total_variation(u, tt)
        assert tv.shape == (3,)
        for r in range(3):
            assert tv[r] == total_variation(u[r], tt)
            assert total_variation(u[r, :, 0], per_second=False) == pytest.approx(
                np.abs(np.diff(u[r, :, 0])).sum(), rel=1e-13)
        np.testing.assert_allclose(total_variation(u, per_second=False),
                                   [np.abs(np.diff(u[r], axis=0)).sum() for r in range(3)],
                                   rtol=1e-13)
    for short in (np.zeros((2, 1, 1)), np.zeros(1)):
        with pytest.raises(ValueError, match="two samples"):
            total_variation(short, per_second=False)
    with pytest.raises(ValueError, match="NaN"):
        total_variation(np.full((2, 3, 1), np.nan), per_second=False)


def test_log_decrement_recovers_damping_ratio():
    for zeta in (0.0025, 0.02, 0.1):
        wn = 2 * np.pi * 2.0
        wd = wn * np.sqrt(1 - zeta ** 2)
        x = np.exp(-zeta * wn * t) * np.cos(wd * t)
        assert log_decrement_damping(t, x) == pytest.approx(zeta, rel=1e-3)


def test_decay_time_and_psd():
    x = np.where(t < 5, np.sin(2 * np.pi * 2 * t),
                 np.exp(-(t - 5)) * np.sin(2 * np.pi * 2 * t))
    assert decay_time(t, x, 5.0) == pytest.approx(-np.log(0.05), abs=0.3)
    rng = np.random.default_rng(0)
    ref = np.sin(2 * np.pi * 2 * t) + 0.01 * rng.normal(size=t.size)
    ctl = 0.1 * np.sin(2 * np.pi * 2 * t) + 0.01 * rng.normal(size=t.size)
    assert psd_reduction_db(ref, ctl, 1000.0, 2.0) == pytest.approx(20.0, abs=0.5)
