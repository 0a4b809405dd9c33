"""The chattering metric means what its name says: the band-limited disturbance has no
power in the chattering band, the ComputedTorque yardstick (which applies only the torque
the task needs) scores at most 1% of SMC's in every scenario where chattering is compared,
and a known chattering component added to a smooth torque is recovered within 5%."""

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Model
from scipy import signal

from smcstudy.study import computed_torque
from smcstudy.core import cosim
from smcstudy.core import metrics
import plant_reference as ref
from smcstudy.core.slave import vec

TARGET = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
LAM = cosim.start_values("SMC")["lambda[1]"]
STD, BAND, SEED = 0.3, 2.0, 2016


def me_disturbance(plant_fmu, times, **params):
    """tau_dist of the Model Exchange plant at `times` (set by fmi2SetTime: no dynamics)."""
    from smcstudy.core.slave import Slave
    md = Slave(plant_fmu).md  # names -> value references
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ty = {v.name: v.type for v in md.modelVariables}
    from fmpy import extract
    m = FMU2Model(guid=md.guid, unzipDirectory=extract(str(plant_fmu)),
                  modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
    m.instantiate()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    for name, value in params.items():
        (m.setInteger if ty[name] == "Integer" else m.setReal)([vr[name]], [value])
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    out = np.empty((len(times), 3))
    sel = [vr[n] for n in vec("tau_dist")]
    for k, t in enumerate(times):
        m.setTime(float(t))
        out[k] = m.getReal(sel)
    m.terminate()
    m.freeInstance()
    return out


@pytest.fixture(scope="module")
def band_limited(plant_fmu):
    times = np.arange(2 ** 16) * 1e-3
    params = {"disturbance_std": STD, "disturbance_kind": 1, "disturbance_bandwidth": BAND,
              "disturbance_seed": SEED}
    return times, me_disturbance(plant_fmu, times, **params)


def test_the_band_limited_disturbance_is_the_specified_multisine(band_limited):
    times, d = band_limited
    expected = ref.band_limited(STD, BAND, SEED, times[::97])
    assert np.max(np.abs(d[::97] - expected)) < 1e-12
    assert np.allclose(np.sqrt(np.mean(d ** 2, axis=0)), STD, rtol=0.1)


def test_the_band_limited_disturbance_has_no_power_above_10_hz(band_limited):
    """Periodogram with a Blackman-Harris window (sidelobes below -92 dB), so leakage
    from the band does not hide or fake power above 10 Hz."""
    times, d = band_limited
    f, p = signal.periodogram(d, fs=1e3, window="blackmanharris", axis=0)
    share = p[f > 10.0].sum(axis=0) / p.sum(axis=0)
    assert np.all(share < 1e-6), share
    assert np.all(p[f < 1.1 * BAND].sum(axis=0) / p.sum(axis=0) > 0.999)  # the window's main lobe


@pytest.fixture(scope="module")
def loops():
    out = {}
    for s in cosim.CHATTER_SCENARIOS:
        pp = cosim.SCENARIOS[s]
        out["SMC", s] = metrics.compute(cosim.closed_loop("SMC", pp), TARGET)
        out["yardstick", s] = metrics.compute(computed_torque.closed_loop(pp, TARGET, LAM), TARGET)
    return out


@pytest.mark.parametrize("scenario", cosim.CHATTER_SCENARIOS)
@pytest.mark.parametrize("figure", metrics.CHATTERING)
def test_the_yardstick_chatters_at_most_one_percent_of_smc(loops, scenario, figure):
    y, smc = loops["yardstick", scenario][figure], loops["SMC", scenario][figure]
    assert y <= 0.01 * smc, (figure, y, smc)


@pytest.mark.parametrize("scenario", cosim.CHATTER_SCENARIOS)
def test_the_yardstick_tracks(loops, scenario):
    """It applies the torque the task needs: after the step the error is tiny."""
    assert loops["yardstick", scenario]["rms_error_late"] < 1e-3


def square(n, amplitude, frequency, dt):
    """A sampled square wave of `frequency` (its half period a whole number of samples)."""
    half = round(0.5 / (frequency * dt))
    assert abs(half * 2 * frequency * dt - 1) < 1e-12
    return amplitude * np.where((np.arange(n) // half) % 2 == 0, 1.0, -1.0)


@pytest.fixture(scope="module")
def smooth_torque():
    """The yardstick's torque in the band-limited scenario, steady-state window."""
    r = computed_torque.closed_loop(cosim.SCENARIOS["uncertain_smooth"], TARGET, LAM)
    late = r["time"] >= metrics.STEP_WINDOW
    return r["tau"][late]


@pytest.mark.parametrize("frequency", [25.0, 50.0, 125.0, 250.0, 500.0])
@pytest.mark.parametrize("amplitude", [0.003, 0.03, 0.3])
def test_a_known_chattering_component_is_recovered_within_5_percent(smooth_torque, amplitude, frequency):
    dt = cosim.STEP
    n = len(smooth_torque)
    sq = square(n, amplitude, frequency, dt)
    tau = smooth_torque + sq[:, None] * np.array([1.0, -0.5, 0.25])
    rms, tv = metrics.chattering(tau, dt)
    scale = np.array([1.0, 0.5, 0.25])
    true_rms = amplitude * np.sqrt(np.mean(scale ** 2))
    true_tv = np.sum(np.abs(np.diff(sq))) * scale.sum() / (dt * (n - 1))
    assert abs(rms / true_rms - 1) < 0.05, (rms, true_rms)
    assert abs(tv / true_tv - 1) < 0.05, (tv, true_tv)
    # A second method, by the spectrum (Welch) instead of a filter: the same RMS.
    welch = np.sqrt(np.mean(metrics.hf_rms(tau, dt) ** 2))
    assert abs(welch / true_rms - 1) < 0.05, (welch, true_rms)


def test_tracking_is_judged_over_the_last_second():
    t = np.arange(8001) * 1e-3
    q = np.tile(TARGET, (len(t), 1))
    assert metrics.tracked(t, q, TARGET)
    q[-500, 1] += 2 * metrics.TRACK_TOL  # off half a second before the end, back at the end
    assert not metrics.tracked(t, q, TARGET)
    q[-500, 1] = TARGET[1]
    q[-1200, 1] += 2 * metrics.TRACK_TOL  # before the window: still tracked
    assert metrics.tracked(t, q, TARGET)


def test_the_floor_is_the_disturbance_through_the_whole_record_filter(band_limited):
    """The metric filters the whole record and cuts the window afterwards: the band-limited
    disturbance alone (the floor) then scores near nothing, while the same steady window
    filtered on its own puts its edges' transients into the band."""
    _, d = band_limited
    dt, record = 1e-3, d[:8001]
    floor_rms, _ = metrics.floor(record, dt)
    windowed_rms, _ = metrics.chattering(-record[2000:], dt)
    assert floor_rms < 3e-5, floor_rms
    assert windowed_rms > 5 * floor_rms, (windowed_rms, floor_rms)


@pytest.mark.parametrize("shape, dt", [((8001, 3), 1e-3), ((8001,), 1e-3), ((32001, 3), 2.5e-4), ((4001, 6), 2e-3),
                                        ((40, 3), 1e-3)])
def test_the_highpass_is_scipys_sosfiltfilt_bit_for_bit(shape, dt):
    """metrics.highpass makes sosfiltfilt's calls itself (to make the initial state once per
    design): the same bits as sosfiltfilt, on noise, a switching torque and a ramp."""
    rng = np.random.default_rng(5)
    t = np.arange(shape[0]) * dt
    sos = signal.butter(metrics.CHATTER_ORDER, metrics.CHATTER_CUTOFF, btype="highpass", fs=1 / dt, output="sos")
    switching = np.sign(np.sin(2 * np.pi * 37 * t)) * 0.3 + 0.1 * t
    for x in (rng.normal(size=shape), np.broadcast_to(switching.reshape((-1,) + (1,) * (len(shape) - 1)), shape)):
        assert np.array_equal(metrics.highpass(x, dt), signal.sosfiltfilt(sos, x, axis=0))
    with pytest.raises(ValueError):  # shorter than the padding: sosfiltfilt's own error
        metrics.highpass(np.ones((10, 3)), 1e-3)
