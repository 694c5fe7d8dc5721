"""The measures L, E, A, the travelled distance and the Meter, against
hand-computed values (paper: sigma = 1/3, E0 = 700 kJ/m, A0 = 100 m/s^2)."""

import math

import numpy as np
import pytest

import libtrav as lt


def test_params_defaults_are_the_papers():
    p = lt.MeasureParams()
    assert p.tau_s == 1.0 and p.obs_rate_hz == 20.0
    assert p.sigma == pytest.approx(1 / 3, abs=1e-15)
    assert p.e0_j_per_m == 700e3 and p.a0_mps2 == 100.0 and p.motor_efficiency == 1.0
    assert p.stuck_ratio == 0.2 and p.stuck_count == 5 and p.dir_min_speed_mps == 0.02
    assert p.window_obs == 20
    assert p.check() is p
    # the dataclass mirrors trav_measure_params_default() field for field
    from libtrav import _lib
    c = _lib.trav_measure_params_default()
    for name, _ in _lib.MeasureParamsStruct._fields_:
        assert getattr(p, name) == getattr(c, name), name


@pytest.mark.parametrize("field, value, text", [
    ("sigma", -1.0, "sigma"), ("e0_j_per_m", 0.0, "E0"), ("a0_mps2", np.nan, "A0"),
    ("stuck_ratio", 1.5, "stuck ratio"), ("stuck_count", 0, "stuck count"),
])
def test_params_check(field, value, text):
    p = lt.MeasureParams(**{field: value})
    with pytest.raises(lt.TravInvalidError, match=text):
        p.check()
    with pytest.raises(lt.TravInvalidError, match=text):
        lt.Meter(1.0, p)
    with pytest.raises(lt.TravInvalidError, match="not a number"):
        lt.MeasureParams(tau_s="x").check()


def test_locomotion_by_hand():
    assert lt.locomotion(1.0, 1.0) == 1.0
    # ((d - d_tau)/d)^2 / (2 sigma^2) with sigma = 1/3: 0.25 * 9 / 2 = 1.125
    assert lt.locomotion(1.0, 0.5) == pytest.approx(math.exp(-1.125), rel=1e-14)
    assert lt.locomotion(2.0, 1.0) == pytest.approx(math.exp(-1.125), rel=1e-14)
    assert lt.locomotion(1.0, 0.0) == pytest.approx(math.exp(-4.5), rel=1e-14)
    assert lt.locomotion(1.0, 2.0) == pytest.approx(math.exp(-4.5), rel=1e-14)  # symmetric
    assert lt.locomotion(1.0, -1.0) == pytest.approx(math.exp(-18.0), rel=1e-12)
    assert lt.locomotion(1.0, 0.5, sigma=0.5) == pytest.approx(math.exp(-0.5), rel=1e-14)
    got = lt.locomotion(1.0, np.array([[1.0, 0.5], [0.0, 2.0]]))
    assert got.shape == (2, 2)
    np.testing.assert_allclose(got, np.exp(-4.5 * (1 - np.array([[1, .5], [0, 2]])) ** 2),
                               rtol=1e-14)
    for d in (0.0, -1.0):
        with pytest.raises(lt.TravInvalidError, match=r"locomotion\("):
            lt.locomotion(d, 0.5)
    with pytest.raises(lt.TravNonFiniteError):
        lt.locomotion(1.0, np.nan)


def test_energy_by_hand():
    assert lt.energy(350e3, 1.0) == pytest.approx(0.5, rel=1e-14)
    assert lt.energy(350e3, 2.0) == pytest.approx(0.25, rel=1e-14)
    assert lt.energy(350e3, 1.0, c=0.5) == pytest.approx(0.25, rel=1e-14)
    assert lt.energy(350e3, 1.0, e0=350e3) == pytest.approx(1.0, rel=1e-14)
    assert lt.energy(2e6, 1.0) == 1.0            # clipped above
    assert lt.energy(-1e5, 1.0) == 0.0           # braking: clipped below
    assert lt.energy(10.0, -0.1) == 1.0          # went backwards: worst
    assert lt.energy(-10.0, -0.1) == 1.0
    assert lt.energy(1.0, 0.0) == 1.0            # work for no distance
    assert lt.energy(0.0, 0.0) == 0.0            # nothing done
    assert lt.energy(-1.0, 0.0) == 0.0
    np.testing.assert_allclose(lt.energy([70e3, 140e3], 1.0), [0.1, 0.2], rtol=1e-14)
    with pytest.raises(lt.TravError):
        lt.energy(1.0, 1.0, e0=0.0)


def test_acceleration_by_hand():
    assert lt.acceleration(0.0) == 0.0
    assert lt.acceleration(50.0) == 0.5
    assert lt.acceleration(100.0) == 1.0
    assert lt.acceleration(250.0) == 1.0
    assert lt.acceleration(5.0, a0=10.0) == 0.5
    with pytest.raises(lt.TravInvalidError):
        lt.acceleration(-1.0)
    with pytest.raises(lt.TravError):
        lt.acceleration(1.0, a0=0.0)


def test_travelled_direction_rules():
    h = math.pi / 2
    # along the start velocity
    assert lt.travelled([0, 0], [1, 1], [2, 0], h) == pytest.approx(1.0)
    assert lt.travelled([0, 0], [3, 4], [3, 4], 0.0) == pytest.approx(5.0)
    # from rest (|v| < 0.02 m/s): the heading gives the direction
    assert lt.travelled([0, 0], [1, 1], [0, 0], h) == pytest.approx(1.0)
    assert lt.travelled([0, 0], [1, 1], [0.01, 0], h) == pytest.approx(1.0)
    assert lt.travelled([0, 0], [1, 1], [0.01, 0], h, min_speed=0.001) == pytest.approx(1.0)
    # rolling back (velocity against the heading): the heading, so negative
    assert lt.travelled([0, 0], [-0.5, 0], [-1, 0], 0.0) == pytest.approx(-0.5)
    # zero displacement
    assert lt.travelled([5, 5], [5, 5], [1, 0], 0.0) == 0.0
    with pytest.raises(lt.TravInvalidError, match="2-vector"):
        lt.travelled([0, 0, 0], [1, 1], [1, 0], 0.0)
    with pytest.raises(lt.TravNonFiniteError):
        lt.travelled([0, np.nan], [1, 1], [1, 0], 0.0)


def test_measure_window():
    m = lt.measure_window(2.0, [0, 0], [1.0, 0], [2, 0], 0.0, 700e3, 30.0)
    assert m["d_m"] == 2.0 and m["d_tau_m"] == 1.0
    assert m["L"] == pytest.approx(math.exp(-1.125), rel=1e-14)
    assert m["E"] == pytest.approx(1.0)
    assert m["A"] == pytest.approx(0.3)
    p = lt.MeasureParams(tau_s=2.0)  # d = v tau
    assert lt.measure_window(1.0, [0, 0], [2, 0], [1, 0], 0.0, 0.0, 0.0, p)["d_m"] == 2.0
    with pytest.raises(lt.TravInvalidError, match="measure_window|speed"):
        lt.measure_window(0.0, [0, 0], [1, 0], [1, 0], 0.0, 0.0, 0.0)


def drive(meter, n_obs, speed, heading, power, accel, t0=0.0, x0=(0.0, 0.0), steps=10,
          dt_obs=0.05):
    """Constant-velocity trajectory observed every dt_obs with `steps`
    simulation steps in between; returns the records."""
    recs = []
    c, s = math.cos(heading), math.sin(heading)
    for k in range(n_obs):
        t = t0 + k * dt_obs
        if k > 0:
            for _ in range(steps):
                meter.step(dt_obs / steps, power, accel)
        r = meter.observe(t, x0[0] + speed * c * (t - t0), x0[1] + speed * s * (t - t0),
                          speed * c, speed * s, heading)
        if r is not None:
            recs.append(r)
    return recs


def test_meter_constant_speed():
    v, P, a, hd = 1.5, 40e3, 7.0, math.radians(30)
    with lt.Meter(v) as m:
        recs = drive(m, 100, v, hd, P, a)
        assert len(recs) == 100 - 20  # one per observation once tau has elapsed
        for k, r in enumerate(recs):
            assert r["t_s"] == pytest.approx(k * 0.05)
            assert r["d_m"] == pytest.approx(v * 1.0)
            assert r["d_tau_m"] == pytest.approx(v * 1.0, rel=1e-12)
            assert r["L"] == pytest.approx(1.0, abs=1e-12)
            # E = P tau / (d E0)
            assert r["E"] == pytest.approx(P * 1.0 / (v * 1.0 * 700e3), rel=1e-9)
            assert r["work_j"] == pytest.approx(P * 1.0, rel=1e-9)
            assert r["A"] == pytest.approx(a / 100.0)
            assert r["a_peak_mps2"] == a
            assert r["heading_rad"] == hd and r["target_speed_mps"] == v
            assert r["stuck"] is False
        assert m.slow_count == 0
        assert set(recs[0]) == {"t_s", "x_m", "y_m", "heading_rad", "target_speed_mps", "L",
                                "E", "A", "d_m", "d_tau_m", "work_j", "a_peak_mps2", "stuck"}


def test_meter_half_speed_and_peak():
    # driving at half the target speed: L = exp(-1.125); one acceleration spike
    with lt.Meter(2.0) as m:
        c = 0
        recs = []
        for k in range(41):
            if k:
                for s in range(10):
                    c += 1
                    m.step(0.005, 1000.0, 150.0 if c == 105 else 1.0)
            r = m.observe(k * 0.05, 1.0 * k * 0.05, 0.0, 1.0, 0.0, 0.0)
            if r:
                recs.append(r)
        assert len(recs) == 21
        for r in recs:
            assert r["L"] == pytest.approx(math.exp(-1.125), rel=1e-9)
        # the spike in step 105 falls between observations 10 and 11: windows
        # starting at observations 0..10 contain it
        assert [r["A"] for r in recs[:11]] == [1.0] * 11
        assert recs[11]["A"] == pytest.approx(0.01)


def test_meter_stuck_rule():
    v = 1.0
    with lt.Meter(v) as m:
        recs = drive(m, 40, v, 0.0, 1000.0, 0.0)  # 20 records, moving
        assert not any(r["stuck"] for r in recs)
        # then the vehicle stops dead at x = 1.95
        x = 39 * 0.05
        stuck = []
        for k in range(40, 70):
            for _ in range(10):
                m.step(0.005, 5000.0, 0.0)
            r = m.observe(k * 0.05, x, 0.0, 0.0, 0.0, 0.0)
            stuck.append((r["d_tau_m"] < 0.2 * v, r["stuck"], m.slow_count))
            if r["t_s"] >= x / v:  # window entirely at rest: d_tau = 0, work > 0
                assert r["d_tau_m"] == 0.0 and r["E"] == 1.0 and r["L"] == pytest.approx(
                    math.exp(-4.5))
        slow = [s for s, _, _ in stuck]
        first_slow = slow.index(True)
        # stuck becomes true at the 5th consecutive slow record and stays true
        flags = [f for _, f, _ in stuck]
        assert flags[:first_slow + 4] == [False] * (first_slow + 4)
        assert all(flags[first_slow + 4:])
        assert [c for _, _, c in stuck][first_slow:first_slow + 6] == [1, 2, 3, 4, 5, 6]
        m.reset()
        assert m.slow_count == 0
        assert drive(m, 20, v, 0.0, 1.0, 0.0, t0=0.0) == []  # a fresh ring buffer


def test_meter_bad_input():
    with pytest.raises(lt.TravInvalidError, match="target speed"):
        lt.Meter(0.0)
    with pytest.raises(lt.TravInvalidError, match="target speed"):
        lt.Meter(-1.0)
    m = lt.Meter(1.0)
    with pytest.raises(lt.TravInvalidError, match="dt must be > 0"):
        m.step(0.0, 1.0, 0.0)
    with pytest.raises(lt.TravInvalidError, match="accel must be >= 0"):
        m.step(0.01, 1.0, -1.0)
    with pytest.raises(lt.TravNonFiniteError, match="not finite"):
        m.step(0.01, np.nan, 0.0)
    assert m.observe(1.0, 0, 0, 0, 0, 0) is None
    with pytest.raises(lt.TravInvalidError, match="time must increase"):
        m.observe(1.0, 0, 0, 0, 0, 0)
    with pytest.raises(lt.TravNonFiniteError):
        m.observe(2.0, np.inf, 0, 0, 0, 0)
    with pytest.raises(lt.TravInvalidError, match="target speed"):
        m.reset(0.0)
    m.close()
    m.close()
    with pytest.raises(lt.TravInvalidError, match="closed"):
        m.step(0.01, 1.0, 0.0)
    m.__del__()
