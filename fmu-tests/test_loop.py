"""The closed loop through the FMUs: the study's fmpy master against the independent
closed-loop reference, the SSP and container orchestrations against the master, and the
metrics against an independent computation."""

import math

import numpy as np
import pytest

from smcstudy.core import cosim
from smcstudy.core import metrics
from smcstudy.engines import orchestrations
from make_reference import LOOP_EVERY, loop_file

RUNS = [(c, s) for c in cosim.CONTROLLERS for s in cosim.SCENARIOS]
# The study's one run that does not track (results/metrics.csv: scored "no: not tracked").
NOT_TRACKED = {("PDParallelSMC", "uncertain_smooth")}


@pytest.mark.parametrize("controller,scenario", RUNS)
def test_master_matches_independent_closed_loop_reference(controller, scenario):
    ref = np.loadtxt(loop_file(controller, scenario), delimiter=",", skiprows=1)
    r = cosim.closed_loop(controller, cosim.SCENARIOS[scenario])
    q, tau = r["q"][::LOOP_EVERY], r["tau"][::LOOP_EVERY]
    assert q.shape == ref[:, 1:4].shape
    assert np.array_equal(r["time"][::LOOP_EVERY], ref[:, 0])
    # Smooth and switching laws alike: 1e-6 rad. In these runs every sign decision of the
    # switching laws agrees with the reference (the torques agree too, to 1e-6 N.m; one
    # flipped sgn(S) would differ by 2 Ka or 2 K). A flip would move q by at most about
    # the chattering band, K h / H ~ 0.1 rad/s in S, i.e. ~1e-2 rad: the tolerance would
    # then have to be that band.
    # With the band-limited disturbance the FMU samples it at each RK4 substep's midpoint
    # (docs/spec.md section 2) where the reference integrates it exactly: q then differs by
    # ~1e-7 rad after 8 s, and FuzzySMC's steepest slope (Kf 1.5 / (1/30) ~ 34 N.m/rad)
    # turns that into ~4e-6 N.m; the switching laws' signs still all agree.
    tau_tol = 1e-5 if cosim.SCENARIOS[scenario].get("disturbance_kind") == 1 else 1e-6
    if controller == "SuperTwistingSMC":
        # k1 |S|^(1/2) has an infinite slope at S = 0: |sqrt(a) - sqrt(b)| <= sqrt(|a - b|),
        # so an S that differs by 1e-7 rad/s (q within 1e-7 rad, lambda = 5) moves the
        # torque by up to k1 3.2e-4 N.m where S crosses zero.
        tau_tol = max(tau_tol, cosim.start_values(controller)["k1[1]"] * math.sqrt(1e-7))
    assert np.max(np.abs(q - ref[:, 1:4])) < 1e-6
    assert np.max(np.abs(tau - ref[:, 4:7])) < tau_tol
    # The loop does what it should: the step is tracked, but where the study finds it is
    # not (PDParallelSMC's small switching gain, 0.1 N.m, against the band-limited 0.3 N.m).
    off = np.max(np.abs(r["q"][-1] - np.array([1.0, math.pi / 4 + 1.0, 1.0])))
    assert (off < 0.05) == ((controller, scenario) not in NOT_TRACKED), off


@pytest.fixture(scope="module")
def orchestration_files():
    for c in cosim.CONTROLLERS:
        orchestrations.write_ssp(c)
        orchestrations.build_container(c)


@pytest.mark.parametrize("controller,scenario", RUNS)
def test_container_fmu_matches_the_master(orchestration_files, controller, scenario):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(orchestrations.container_path(controller))) == []
    # The whole run: the container steps the same two FMUs in the same order, so it
    # must equal the master bit for bit, not only at first.
    t, q, tau = orchestrations.run_container(controller, scenario, stop=cosim.STOP)
    r = cosim.closed_loop(controller, cosim.SCENARIOS[scenario])
    assert len(t) == len(r["time"]) == round(cosim.STOP / cosim.STEP) + 1
    assert np.array_equal(q, r["q"]) and np.array_equal(tau, r["tau"])


@pytest.mark.parametrize("controller,scenario", RUNS)
def test_ssp_matches_the_master_on_the_fmpy_ssp_schedule(orchestration_files, controller, scenario):
    t, q, tau = orchestrations.run_ssp(controller, scenario, stop=1.0)
    jac = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], stop=1.0, scheme="jacobi")
    n = len(t)
    assert n >= 999
    # fmpy.ssp's row k holds the values after step k.
    assert np.max(np.abs(q - jac["q"][1:n + 1])) < 1e-9
    assert np.max(np.abs(tau - jac["tau"][1:n + 1])) < 1e-9
    # Its Jacobi schedule delays the measurement by one step: the loops differ, visibly.
    gs = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], stop=1.0)
    assert np.max(np.abs(jac["q"] - gs["q"])) > 1e-4


def filtered_hf_rms(x, dt, cutoff=50.0):
    from scipy import signal
    tt = np.arange(len(x)) * dt
    x = x - np.polyval(np.polyfit(tt, x, 1), tt)
    y = signal.sosfiltfilt(signal.butter(8, cutoff, "highpass", fs=1.0 / dt, output="sos"), x)
    m = len(y) // 10
    return float(np.sqrt(np.mean(y[m:len(y) - m] ** 2)))


def test_hf_metric_has_no_leakage_and_agrees_with_a_filter():
    """A smooth, non-periodic step response has no torque above 50 Hz: a plain FFT
    high-pass reports ~1e-2 for it (leakage of the jump between the ends); a 120 Hz sine
    on top of it is measured at its RMS."""
    dt = 1e-3
    t = np.arange(0.0, 7.0, dt)
    smooth = 1.0 - np.exp(-t / 0.3)
    assert metrics.hf_rms(smooth, dt, 50.0) < 1e-5
    assert filtered_hf_rms(smooth, dt) < 1e-5
    a = 0.01
    for x in [smooth + a * np.sin(2 * np.pi * 120 * t), smooth + a * np.sign(np.sin(2 * np.pi * 200 * t + 0.1))]:
        want = filtered_hf_rms(x, dt)
        assert want == pytest.approx(metrics.hf_rms(x, dt, 50.0), rel=1e-3)
        assert a / 2 < want < a * 1.01


def independent_metrics(t, q, tau, target):
    """The docs/spec.md section 5 metrics written again with plain loops (the high-frequency part by
    a filter, not a spectrum)."""
    n = len(t)
    out = {}
    rises = []
    for i in range(3):
        y0, y1 = q[0][i], target[i]
        t10 = next(t[k] for k in range(n) if (q[k][i] - y0) / (y1 - y0) >= 0.1)
        t90 = next(t[k] for k in range(n) if (q[k][i] - y0) / (y1 - y0) >= 0.9)
        rises.append(t90 - t10)
    out["rise_time_mean"] = sum(rises) / 3
    early = [k for k in range(n) if t[k] < metrics.STEP_WINDOW - 1e-12]
    out["overshoot_pct"] = max(max(0.0, max((q[k][i] - target[i]) * math.copysign(1, target[i] - q[0][i])
                                            for k in early)) / abs(target[i] - q[0][i]) * 100 for i in range(3))
    sq = [(q[k][i] - target[i]) ** 2 for k in range(n) for i in range(3)]
    out["rms_error"] = math.sqrt(sum(sq) / len(sq))
    late = [(q[k][i] - target[i]) ** 2 for k in range(n) for i in range(3) if t[k] >= 2.0 - 1e-12]
    out["rms_error_late"] = math.sqrt(sum(late) / len(late))
    out["peak_torque"] = max(abs(x) for row in tau for x in row)
    lk = [k for k in range(n) if t[k] >= metrics.STEP_WINDOW - 1e-12]
    out["torque_tv"] = sum(abs(tau[k + 1][i] - tau[k][i]) for k in lk[:-1] for i in range(3)) / (t[lk[-1]] - t[lk[0]])
    # High-frequency RMS by another method than the metric's (Welch spectrum): a
    # time-domain 8th-order Butterworth high-pass, run forwards and backwards, on the
    # linearly detrended signal; RMS without the first and last 10% (filter transients).
    out["chattering_rms"] = math.sqrt(sum(filtered_hf_rms(np.array([tau[k][i] for k in lk]), t[1] - t[0],
                                                          metrics.CHATTER_CUTOFF) ** 2 for i in range(3)) / 3)
    return out


@pytest.mark.parametrize("controller", ["SMC", "FuzzySMC"])
def test_metrics_equal_an_independent_computation(controller):
    r = cosim.closed_loop(controller, cosim.SCENARIOS["uncertain_smooth"], stop=4.0)
    target = np.array([1.0, math.pi / 4 + 1.0, 1.0])
    got = metrics.compute(r, target)
    want = independent_metrics(list(r["time"]), r["q"].tolist(), r["tau"].tolist(), target)
    for k, v in want.items():
        if k == "chattering_rms":  # two methods: agree to their resolution
            assert got[k] == pytest.approx(v, rel=0.1), k
        else:
            assert got[k] == pytest.approx(v, rel=1e-9, abs=1e-12), k
    assert got["torque_tv"] > 0 and got["chattering_rms"] > 0
