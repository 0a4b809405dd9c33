"""The Actuator and Sensor FMUs under fmpy against their independent references
(parasitic_reference.py: scipy's matrix exponential for the actuator's lags, numpy for the
sensor), their ideal settings, and their FMU state."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

import parasitic_reference as ref
from conftest import fmu_path
from smcstudy.core import models
from smcstudy.core.slave import Slave, vec

H, N = 1e-3, 200


@pytest.mark.parametrize("name", models.PARASITICS)
def test_fmpy_validation_finds_no_problem(name):
    assert validate_fmu(str(fmu_path(name))) == []


def commands(seed, n=N):
    """A command that switches sign and size often, like a sliding-mode torque."""
    rng = np.random.default_rng(seed)
    return rng.choice([-1.0, 1.0], size=(n, 3)) * rng.uniform(0.2, 1.5, size=(n, 3))


def run_actuator(params, cmd, h=H, steps=None):
    steps = steps if steps is not None else [h] * len(cmd)
    s = Slave(fmu_path("Actuator"))
    try:
        s.start(params)
        t, out = 0.0, []
        for k, c in enumerate(cmd):
            s.set(dict(zip(vec("tau_cmd"), c)))
            out.append(s.get(vec("tau")))
            s.fmu.doStep(t, steps[k])
            t += steps[k]
        out.append(s.get(vec("tau")))
        return np.array(out)
    finally:
        s.close()


ACTUATORS = [
    {"order": 1, "mu": 0.003},
    {"order": 2, "mu": 0.002},
    {"order": 2, "mu": 0.01, "delay": 0.0025},
    {"order": 2, "mu": 0.004, "delay": 0.003},  # three whole steps
    {"order": 1, "mu": 0.002, "rate_limit": 300.0, "tau_limit": 0.8},
    {"order": 2, "mu": 0.0, "rate_limit": 500.0, "delay": 0.0015},
    {"order": 2, "mu": 0.0, "delay": 0.002},
]


@pytest.mark.parametrize("params", ACTUATORS, ids=lambda p: ",".join(f"{k}={v}" for k, v in p.items()))
def test_actuator_matches_the_matrix_exponential_reference(params):
    cmd = commands(len(ACTUATORS) + int(1e4 * params["mu"]))
    got = run_actuator(params, cmd)
    times = np.arange(N + 1) * H
    kw = {"order": params["order"], "mu": params["mu"], "delay": params.get("delay", 0.0),
          "tau_limit": params.get("tau_limit", 0.0), "rate": params.get("rate_limit", 0.0)}
    for i in range(3):
        want = ref.actuator(times, cmd[:, i], **kw)
        assert np.allclose(got[:, i], want, rtol=1e-9, atol=1e-11), (params, i, np.abs(got[:, i] - want).max())


def test_actuator_is_exact_whatever_the_step_size():
    """One step of 10 ms gives what ten steps of 1 ms give (a constant command): no
    time-stepping rule inside."""
    cmd = np.array([[0.7, -0.3, 1.1]])
    one = run_actuator({"order": 2, "mu": 0.003}, cmd, steps=[0.01])[-1]
    ten = run_actuator({"order": 2, "mu": 0.003}, np.repeat(cmd, 10, axis=0))[-1]
    assert np.allclose(one, ten, rtol=1e-12, atol=1e-15)


def test_the_limits_bound_the_applied_torque_and_its_rate():
    got = run_actuator({"order": 2, "mu": 0.001, "tau_limit": 0.6, "rate_limit": 250.0}, commands(3) * 3)
    assert np.abs(got).max() <= 0.6 * (1 + 1e-12)
    assert np.abs(np.diff(got, axis=0)).max() <= 250.0 * H * (1 + 1e-9)


def test_an_ideal_actuator_passes_the_command_through_exactly():
    cmd = commands(4)
    got = run_actuator({"mu": 0.0}, cmd)
    assert np.array_equal(got[:-1], cmd)


def run_sensor(params, q, dq):
    s = Slave(fmu_path("Sensor"))
    try:
        s.start(params)
        out = []
        for k in range(len(q)):
            s.set(dict(zip(vec("q") + vec("dq"), list(q[k]) + list(dq[k]))))
            out.append(s.get(vec("q_meas") + vec("dq_meas")))
            s.fmu.doStep(k * H, H)
        return np.array(out)
    finally:
        s.close()


def motion(seed=5, n=N):
    t = np.arange(n) * H
    rng = np.random.default_rng(seed)
    w, a = rng.uniform(1, 20, 3), rng.uniform(0.01, 0.5, 3)
    return t, 0.3 + a * np.sin(np.outer(t, w)), a * w * np.cos(np.outer(t, w))


SENSORS = [
    {},
    {"counts": 1024, "noise_q": 1e-4, "delay": 2, "velocity": 1, "filter": 0.005},
    {"counts": 0, "noise_q": 2e-3, "noise_dq": 0.05, "velocity": 0, "seed": 77, "delay": 1},
    {"counts": 256, "velocity": 1, "filter": 0.0},
]


@pytest.mark.parametrize("params", SENSORS, ids=lambda p: ",".join(f"{k}={v}" for k, v in p.items()) or "defaults")
def test_sensor_matches_the_numpy_reference(params):
    t, q, dq = motion()
    got = run_sensor(params, q, dq)
    want = ref.sensor(t, q, dq, **params)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12), np.abs(got - want).max()


def test_an_ideal_sensor_reports_its_input_exactly():
    t, q, dq = motion(6)
    got = run_sensor({"counts": 0, "velocity": 0}, q, dq)
    assert np.array_equal(got, np.hstack([q, dq]))


def test_sensor_noise_replays_from_the_seed_and_has_its_std():
    t, q, dq = motion(7, n=2000)
    p = {"counts": 0, "noise_q": 0.01, "velocity": 0, "noise_dq": 0.1, "seed": 9}
    a, b = run_sensor(p, q, dq), run_sensor(p, q, dq)
    assert np.array_equal(a, b)
    assert abs(np.std(a[:, :3] - q) / 0.01 - 1) < 0.05 and abs(np.std(a[:, 3:] - dq) / 0.1 - 1) < 0.05
    c = run_sensor(dict(p, seed=10), q, dq)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("name,params", [("Actuator", {"order": 2, "mu": 0.003, "delay": 0.0025}),
                                         ("Sensor", {"counts": 512, "delay": 3, "noise_q": 1e-3})])
def test_a_state_saved_and_restored_replays_the_run(name, params):
    """The FMU state holds the lags, the delay line and the sensor's memory: serialized at
    step 50, deserialized at step 120, steps 50..120 come out again bit for bit."""
    _, q, dq = motion(8)
    inputs = commands(8) if name == "Actuator" else np.hstack([q, dq])
    names = vec("tau_cmd") if name == "Actuator" else vec("q") + vec("dq")
    outs = vec("tau") if name == "Actuator" else vec("q_meas") + vec("dq_meas")
    s = Slave(fmu_path(name))
    try:
        s.start(params)

        def steps(k0, k1):
            got = []
            for k in range(k0, k1):
                s.set(dict(zip(names, inputs[k])))
                got.append(s.get(outs))
                s.fmu.doStep(k * H, H)
            return np.array(got)

        first = steps(0, 50)
        blob = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
        run = steps(50, 120)
        state = s.fmu.deSerializeFMUstate(blob)
        s.fmu.setFMUstate(state)
        again = steps(50, 120)
        s.fmu.freeFMUstate(state)
        assert np.array_equal(run, again) and len(first) == 50
    finally:
        s.close()


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("controller", ["SMC", "SuperTwistingSMC"])
def test_the_loop_through_ideal_parasitics_is_the_loop_without_them(controller, fmi):
    """controller -> Actuator -> plant -> Sensor -> controller with every parasitic effect
    off gives today's loop bit for bit (2 s of the uncertain scenario)."""
    from smcstudy.core import cosim
    plain = cosim.closed_loop(controller, cosim.SCENARIOS["uncertain"], stop=2.0, fmi=fmi)
    ideal = cosim.closed_loop(controller, cosim.SCENARIOS["uncertain"], stop=2.0, fmi=fmi,
                              parasitics=cosim.IDEAL_PARASITICS)
    for k in plain:
        assert np.array_equal(plain[k], ideal[k]), k
    real = cosim.closed_loop(controller, cosim.SCENARIOS["uncertain"], stop=2.0, fmi=fmi,
                             parasitics={"Actuator": {}, "Sensor": {}})
    assert not np.array_equal(real["tau_in"], real["tau"])  # the defaults do act


def test_the_drive_container_is_the_masters_loop_with_the_drive():
    """The container FMU with the Actuator and Sensor at their defaults steps the same four
    FMUs in the master's order: the same loop bit for bit (the gain sweep's drive runs)."""
    from fmpy.validation import validate_fmu as validate
    from smcstudy.core import cosim
    from smcstudy.engines import orchestrations
    orchestrations.build_container("SMC", drive=True)
    assert validate(str(orchestrations.container_path("SMC", drive=True))) == []
    t, q, tau, applied = orchestrations.run_container("SMC", "uncertain_smooth", stop=1.0, drive=True)
    r = cosim.closed_loop("SMC", cosim.SCENARIOS["uncertain_smooth"], stop=1.0,
                          parasitics={"Actuator": {}, "Sensor": {}})
    assert np.array_equal(t, r["time"])
    assert np.array_equal(q, r["q"]) and np.array_equal(tau, r["tau"]) and np.array_equal(applied, r["tau_in"])
    assert np.max(np.abs(applied - tau)) > 0.1  # the drive is in the loop


def test_the_yardstick_takes_the_same_drive():
    """ComputedTorque through ideal parasitics is the yardstick without them bit for bit;
    through the drive's defaults its applied torque lags its own and it reads the Sensor."""
    from smcstudy.core import cosim
    from smcstudy.study import computed_torque as ct
    target = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
    lam = cosim.start_values("SMC")["lambda[1]"]
    plant = cosim.SCENARIOS["uncertain_smooth"]
    plain = ct.closed_loop(plant, target, lam, stop=1.0)
    ideal = ct.closed_loop(plant, target, lam, stop=1.0, parasitics=cosim.IDEAL_PARASITICS)
    for k in plain:
        assert np.array_equal(plain[k], ideal[k]), k
    drive = ct.closed_loop(plant, target, lam, stop=1.0, parasitics={"Actuator": {}, "Sensor": {}})
    assert np.max(np.abs(drive["tau_in"] - drive["tau"])) > 0.01
    assert not np.array_equal(drive["q"], plain["q"])


@pytest.mark.parametrize("step,actuator", [(5e-4, {}), (2e-3, {}), (1e-3, {"mu": 0.01}), (1e-3, {"delay": 1e-3}),
                                           (2e-3, {"mu": 0.005, "delay": 2e-3})])
def test_a_drive_container_at_another_step_or_actuator_is_the_masters_loop_there(step, actuator):
    """Drive containers at h = 0.5 and 2 ms, at mu = 10 ms and with a delay (as `smcstudy sweep --drive` runs them)
    run containers whose components step once per communication step, with the Actuator's mu
    and delay set through the container: the master's loop there bit for bit (a container
    stepping its components at 1 ms inside a 2 ms step would not be)."""
    from fmpy import simulate_fmu
    from smcstudy.core import cosim
    from smcstudy.engines import orchestrations
    path = orchestrations.build_container("SuperTwistingSMC", drive=True, step=step, actuator=actuator)
    assert validate_fmu(str(path)) == [] and path.parent != orchestrations.FMU_DIR
    r = simulate_fmu(str(path), stop_time=0.5, step_size=step, output_interval=step, output=[
        "plant.q[1]", "plant.q[2]", "plant.q[3]", "actuator.tau[1]", "actuator.tau[2]", "actuator.tau[3]"])
    m = cosim.closed_loop("SuperTwistingSMC", cosim.SCENARIOS["nominal"], stop=0.5, step=step,
                          parasitics={"Actuator": actuator, "Sensor": {}})
    assert np.array_equal(r["time"], m["time"])
    for i in range(3):
        assert np.array_equal(r[f"plant.q[{i + 1}]"], m["q"][:, i])
        assert np.array_equal(r[f"actuator.tau[{i + 1}]"], m["tau_in"][:, i])


def test_a_drive_container_refuses_an_actuator_setting_it_cannot_set():
    from smcstudy.engines import orchestrations
    with pytest.raises(ValueError, match="tau_limit: a drive sets only mu, delay"):
        orchestrations.build_container("SMC", drive=True, actuator={"tau_limit": 1.0})
    with pytest.raises(ValueError, match="only with the drive"):
        orchestrations.build_container("SMC", actuator={"mu": 0.005})
