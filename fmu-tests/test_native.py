"""The compiled kernels the study's Python side runs (smcstudy.native) and the container
loop built on them, each against an independent implementation: the exact sum against
rational arithmetic (fractions.Fraction: another method, no floating point at all), the
compiled per-step loop against the same FMU stepped from Python through fmpy, and the
study's container runs against the Gauss-Seidel master of two (or four) FMUs."""

import math
import random
from fractions import Fraction

import numpy as np
import pytest

from smcstudy import native
from smcstudy.core import cosim
from smcstudy.core.loop import FMUFailed
from smcstudy.engines import container_run


def exact(xs):
    """The sum rounded once to the nearest double (ties to even): Fraction's float() does."""
    return float(sum((Fraction(x) for x in xs), Fraction(0)))


def draws(seed, cases=3000):
    rng = random.Random(seed)
    for i in range(cases):
        n = rng.choice([0, 1, 2, 3, 7, 100, 1000])
        kind = i % 4
        if kind == 0:  # ordinary values
            yield [rng.uniform(-1, 1) for _ in range(n)]
        elif kind == 1:  # every exponent, subnormals included
            yield [rng.uniform(-1, 1) * 2.0 ** rng.randint(-1074, 900) for _ in range(n)]
        elif kind == 2:  # heavy cancellation
            xs = [rng.uniform(-1, 1) * 2.0 ** rng.randint(-60, 60) for _ in range(n)]
            xs += [-x for x in xs[:n // 2]]
            rng.shuffle(xs)
            yield xs
        else:  # ties and extremes
            yield [rng.choice([1.0, -1.0, 1e-16, 1e16, -1e16, 2.0 ** -53, 2.0 ** 53, 5e-324, -0.0]) for _ in range(n)]


def test_the_exact_sum_is_the_correctly_rounded_sum():
    bad = [xs for xs in draws(2026) if native.fsum(np.array(xs)) != exact(xs)]
    assert not bad, f"{len(bad)} sums differ from the rational sum, first {bad[0][:4]}"


def test_the_exact_sum_spills_a_full_exponent_bin_exactly():
    """Thousands of values of one exponent and sign pass a bin's 2^62 limit several times."""
    rng = random.Random(41)
    for sign in (1.0, -1.0):
        xs = [sign * rng.uniform(0.5, 1.0) for _ in range(5000)] + [sign * 2.0 ** -1074] * 3
        assert native.fsum(np.array(xs)) == exact(xs)
    xs = [rng.uniform(0.5, 1.0) for _ in range(3000)] + [-rng.uniform(0.5, 1.0) for _ in range(3000)]
    assert native.fsum(np.array(xs)) == exact(xs)


def test_the_exact_sum_equals_math_fsum_bit_for_bit_and_its_specials():
    for xs in draws(7, 500):
        a, b = native.fsum(np.array(xs)), math.fsum(xs)
        assert a == b and math.copysign(1, a) == math.copysign(1, b)
    assert math.isnan(native.fsum(np.array([1.0, math.nan])))
    assert native.fsum(np.array([math.inf, 1.0])) == math.inf
    with pytest.raises(OverflowError):  # math.fsum's own error, not a wrong number
        native.fsum(np.array([1.7e308, 1.7e308]))
    assert native.fsum(np.zeros((4, 3))) == 0.0 and native.fsum(np.array([])) == 0.0


def test_the_compiled_loop_gives_the_trace_of_a_python_loop():
    """The container stepped by native.smc_loop and by fmpy's calls one step at a time."""
    the_loop = container_run.loop("SMC")
    names = container_run.NAMES
    fast = the_loop.run({"plant.Ia": 0.011}, 0.5, 1e-3, names)
    f = the_loop.fmu
    f.reset()
    f.setupExperiment(startTime=0.0, stopTime=0.5)
    f.enterInitializationMode()
    the_loop._set({"plant.Ia": 0.011})
    f.exitInitializationMode()
    vr = [the_loop.vr[n] for n in names]
    slow = [f.getReal(vr)]
    for k in range(500):
        f.doStep(k * 1e-3, 1e-3)
        slow.append(f.getReal(vr))
    the_loop.state = "used"
    assert np.array_equal(fast, np.array(slow))


def test_a_failing_run_reports_where_and_keeps_the_rows_before():
    """A weak SMC gain under a strong disturbance (a run of the sweep) lets the rotor tumble
    into the singularity: the step that fails is named and the rows up to it are kept; the
    next run starts afresh."""
    the_loop = container_run.loop("SMC")
    tumbling = {"plant.Ia": 0.011194211526826845, "plant.Ic": 0.020302478386239085,
                "plant.disturbance_std": 0.2746772328232835, "plant.disturbance_seed": 866370233,
                "plant.disturbance_kind": 1, **{f"controller.K[{i}]": 0.03 for i in (1, 2, 3)}}
    with pytest.raises(FMUFailed, match=r"fmi2DoStep at t = [0-9.]+ failed: .*singular"):
        the_loop.run(tumbling, 8.0, 1e-3, container_run.NAMES)
    rows = the_loop.trace()
    assert 1 < len(rows) < 8001 and np.all(np.isfinite(rows))
    again = container_run.closed_loop("SMC")
    assert len(again["time"]) == 8001


CASES = [("SMC", "nominal", None, {}), ("SaturationSMC", "uncertain", {"phi[1]": 0.3, "phi[2]": 0.3, "phi[3]": 0.3}, {}),
         ("FuzzySMC", "uncertain_smooth", None, {}), ("PDParallelSMC", "uncertain", None, {}),
         ("SuperTwistingSMC", "nominal", None, {})]


@pytest.mark.parametrize("controller,scenario,values,_", CASES)
def test_the_study_container_run_is_the_masters_loop_bit_for_bit(controller, scenario, values, _):
    pp = cosim.SCENARIOS[scenario]
    a, b = cosim.closed_loop(controller, pp, values), container_run.closed_loop(controller, pp, values)
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("controller,actuator", [("SMC", {}), ("FuzzySMC", {"delay": 2e-3}),
                                                 ("SuperTwistingSMC", {"delay": 1e-3}), ("SuperTwistingSMC", {"delay": 3e-3})])
def test_the_drive_container_run_is_the_masters_four_fmu_loop_bit_for_bit(controller, actuator):
    """With the Actuator and the Sensor; one container per set of the Actuator's names, the
    values set on each run (delay 1 and 3 ms from one container)."""
    pp = cosim.SCENARIOS["uncertain"]
    a = cosim.closed_loop(controller, pp, parasitics={"Actuator": actuator, "Sensor": {}})
    b = container_run.closed_loop(controller, pp, drive=True, actuator=actuator)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_the_container_configuration_is_written_compact():
    """fmpy's runtime reads resources/container.json one byte per read() at every
    instantiation: the containers carry it without indentation, the same JSON value."""
    import json
    import zipfile
    from smcstudy.engines import orchestrations
    for drive in (False, True):
        path = orchestrations.container_path("SMC", drive)
        if not path.is_file():
            orchestrations.build_container("SMC", drive)
        raw = zipfile.ZipFile(path).read(orchestrations.CONFIGURATION)
        config = json.loads(raw)
        assert raw == json.dumps(config, separators=(",", ":")).encode() and config["components"]
