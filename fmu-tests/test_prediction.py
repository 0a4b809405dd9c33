"""The describing-function prediction (smcstudy.chatter): the harmonic balance against the
exact cycle of a case with a closed form, the describing functions against quadrature, the
measurement against signals of known content, and results/prediction.md and
results/parasitic.md against a rerun of their first rows."""

import math

import numpy as np
import pytest
from scipy import integrate, signal

from smcstudy.chatter import describing, harmonic, parasitic, prediction
from smcstudy.core import cosim, metrics


def test_relay_with_an_integrator_and_a_delay_gives_the_exact_cycle():
    """u = -K sgn(S), J S' = u(t - tau): the exact cycle is a triangle of period 4 tau and
    peak K tau / J, whose first harmonic is 8 K tau / (pi^2 J): the harmonic balance is exact."""
    for J, K, tau in [(0.01, 1.0, 0.003), (0.02, 0.3, 0.0105)]:
        c = describing.relay(describing.Loop(J=J, lam=0.0, h=0.0, order=1, mu=0.0, delay=tau), K)
        assert c.frequency == pytest.approx(1 / (4 * tau), rel=1e-9)
        assert c.amplitude_S == pytest.approx(8 * K * tau / (math.pi**2 * J), rel=1e-9)


def first_harmonic_gain(f, a):
    """b1 / a of f(a sin theta), by quadrature."""
    b1, _ = integrate.quad(lambda th: f(a * math.sin(th)) * math.sin(th), 0, 2 * math.pi, limit=200)
    return b1 / (math.pi * a)


def test_describing_functions_match_quadrature():
    K, phi = 1.3, 0.2
    for a in (0.21, 0.3, 1.0, 7.0):
        assert describing.saturation_gain(a, K, phi) == pytest.approx(
            first_harmonic_gain(lambda x: K * min(max(x / phi, -1), 1), a), rel=1e-7)
    assert describing.saturation_gain(0.1, K, phi) == K / phi
    for a in (0.01, 0.5, 3.0):
        assert describing.ST_GAIN / math.sqrt(a) == pytest.approx(
            first_harmonic_gain(lambda x: math.sqrt(abs(x)) * np.sign(x), a), rel=1e-7)


def test_the_boundary_layer_cycle_starts_at_the_largest_phi():
    loop = describing.Loop(J=0.01, lam=5.0, h=1e-3, order=2, mu=5e-3)
    edge = describing.largest_phi(loop, 1.0)
    assert describing.saturation(loop, 1.0, edge * 1.01) is None
    c = describing.saturation(loop, 1.0, edge * 0.99)
    assert c is not None and c.amplitude_S > edge * 0.99
    assert describing.relay(loop, 1.0).frequency == pytest.approx(c.frequency)


def test_dominant_recovers_frequency_and_first_harmonic():
    t = np.arange(6000) * 1e-3
    rng = np.random.default_rng(1)
    for f0, amp in [(62.5, 0.3), (7.1, 1.2), (140.0, 0.05)]:
        x = amp * np.sin(2 * math.pi * f0 * t + 0.4) + 0.2 * np.sin(2 * math.pi * 0.5 * t) \
            + 0.02 * amp * rng.standard_normal(len(t))
        f, a = harmonic.dominant(t, x)
        assert f == pytest.approx(f0, rel=1e-4) and a == pytest.approx(amp, rel=1e-2)
    # A triangle: first harmonic 8 / pi^2 of its peak; sampled at 20 points a period, its
    # harmonics 19, 21, 39, 41, ... alias onto the first and add 0.8 % (sum of 1 / k^2).
    tri = 0.3 * signal.sawtooth(2 * math.pi * 50 * t, 0.5)
    aliased = 1 + sum(1 / k**2 for m in range(1, 2000) for k in (20 * m - 1, 20 * m + 1))
    assert harmonic.dominant(t, tri)[1] == pytest.approx(8 / math.pi**2 * 0.3 * aliased, rel=1e-4)


def test_the_committed_table_is_what_the_loops_give():
    """results/prediction.md's rows of the first case and the first phi scan, rerun."""
    text = (cosim.ROOT / "results" / "prediction.md").read_text()
    lines = prediction.report(prediction.rows(quick=True), prediction.phi_scan(quick=True))
    table = [ln for ln in lines if ln.startswith("| ") and not ln.startswith("| law") and not ln.startswith("| mu")]
    assert table and all(row in text for row in table), [row for row in table if row not in text]


def test_rate_rms_of_a_sinusoid():
    """The applied torque's rate RMS of A sin(w t): A w / sqrt(2), up to the differences'
    sinc factor (sin(w dt / 2) / (w dt / 2)), which is known exactly."""
    dt, w, amp = 1e-3, 2 * math.pi * 30.0, 0.4
    t = np.arange(8001) * dt
    tau = np.column_stack([amp * np.sin(w * t + p) for p in (0.0, 1.0, 2.0)])
    late = t >= 2.0 - 1e-12
    sinc = math.sin(w * dt / 2) / (w * dt / 2)
    assert metrics.rate_rms(tau, dt, late) == pytest.approx(amp * w / math.sqrt(2) * sinc, rel=2e-3)


def test_the_committed_parasitic_table_is_what_the_loops_give():
    """results/parasitic.md's rows of the quick cases (the ideal loop and the drive at 1 ms), rerun."""
    text = (cosim.ROOT / "results" / "parasitic.md").read_text()
    table = [ln for ln in parasitic.report(parasitic.rows(quick=True)) if ln.startswith("| ") and not ln.startswith("| case")]
    assert len(table) == 2 * (len(cosim.CONTROLLERS) + 1)  # every law and the yardstick
    assert all(row in text for row in table), [row for row in table if row not in text]


def test_the_exact_relay_cycles_are_fixed_points_of_the_relay_loop_and_the_others_are_not():
    """Each listed cycle, started from its state, is reproduced by iterating the loop with the
    relay itself (x <- A x - K B sign(S x)) for 10 periods; a half-period not listed is not a
    cycle of that loop (its antiperiodic start breaks the relay's sign)."""
    import numpy as np
    from smcstudy.chatter import tsypkin
    J, lam, h, K, mu = 0.01, 5.0, 1e-3, 1.0, 2e-3
    for delay in (0, 1):
        found = tsypkin.cycles(J, lam, h, K, mu, 2, delay, n_max=60)
        A, B, S, _ = tsypkin.system(J, lam, h, mu, 2, delay)
        listed = {c.half_period for c in found}
        assert listed, delay
        for N in range(1, 61):
            power = np.linalg.matrix_power(A, N)
            forced = sum(np.linalg.matrix_power(A, N - 1 - j) @ B for j in range(N))
            x0 = np.linalg.solve(np.eye(len(B)) + power, K * forced)
            x, ok = x0.copy(), True
            for k in range(20 * N):
                want = 1.0 if (k // N) % 2 == 0 else -1.0
                ok &= bool(np.sign(S @ x) == want)
                x = A @ x - K * B * np.sign(S @ x)
            assert ok == (N in listed), (delay, N)
            if ok:
                assert np.allclose(x, x0, atol=1e-9)


def test_the_symmetric_tolerance_is_the_same_either_way():
    assert prediction.within(1.099, 1.0, 0.1) and prediction.within(1.0, 1.099, 0.1)
    assert not prediction.within(1.12, 1.0, 0.1) and not prediction.within(1.0, 1.12, 0.1)
    assert not prediction.within(1.0, math.nan, 0.1)


def test_a_cycle_that_is_two_tones_is_not_one_tone():
    import numpy as np
    from smcstudy.chatter import harmonic
    t = np.arange(3000) * 1e-3
    one = np.sin(2 * np.pi * 50 * t)
    two = np.where(t < 1.5, np.sin(2 * np.pi * 50 * t), 0.8 * np.sin(2 * np.pi * 55.6 * t))
    f, a, tone = harmonic.steady(t, one)
    assert tone and abs(f - 50) < 0.05 and abs(a - 1) < 0.01
    assert not harmonic.steady(t, two)[2]


def test_the_drive_exchanged_finer_is_the_loop_at_one_exchange_and_converges_to_the_plants_own_steps():
    """drive_substeps = 1 is the loop as it was; with an ideal Actuator and Sensor, N = 2
    exchanges per step differ from one only by the plant's integration over two half steps
    (its stepping), far below the signals."""
    import numpy as np
    drive = {"Actuator": cosim.IDEAL_PARASITICS["Actuator"], "Sensor": cosim.IDEAL_PARASITICS["Sensor"]}
    one = cosim.closed_loop("SMC", cosim.SCENARIOS["nominal"], stop=0.5, parasitics=drive)
    same = cosim.closed_loop("SMC", cosim.SCENARIOS["nominal"], stop=0.5, parasitics=drive, drive_substeps=1)
    assert all(np.array_equal(one[k], same[k]) for k in one)
    two = cosim.closed_loop("SMC", cosim.SCENARIOS["nominal"], stop=0.5, parasitics=drive, drive_substeps=2)
    gap = np.max(np.abs(two["q"] - one["q"]))
    assert 0 < gap < 1e-6, gap
    with pytest.raises(ValueError, match="drive_substeps"):
        cosim.closed_loop("SMC", cosim.SCENARIOS["nominal"], stop=0.1, drive_substeps=2)


def test_the_hold_tables_cycles_settle_and_the_runs_sit_on_them():
    rows = prediction.hold_rows(quick=True)
    assert {r["substeps"] for r in rows} == set(prediction.HOLD_SUBSTEPS[:2])
    assert all(prediction.on_cycle(r) for r in rows if r["one_tone"])
