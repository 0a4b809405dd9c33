"""The study's yardstick: a controller that applies the torque the task needs and nothing
else. Computed torque with the true plant (the scenario's Ia, Ic) and the true disturbance
at the sample (the plant's tau_dist output), plus a smooth PD on the error:

    tau = H(q) (ddq_ref + KD (dq_ref - dq) + KP (q_ref - q)) + B(q) v1 + C(q) v2 - tau_dist

so the error obeys e'' + KD e' + KP e = 0 between samples. It runs in this Python master,
sampled like the controller FMUs (one torque per communication step, held), against the
plant FMU. Its chattering (torque above metrics.CHATTER_CUTOFF) is what the chattering
metric reads when a law adds none: a metric that counts needed torque fails on it."""

import numpy as np

from smcstudy.core import cosim
from smcstudy.core.slave import Slave

NAME = "ComputedTorque"
# Critically damped PD at OMEGA rad/s (10-90% rise about 3.36 / OMEGA = 0.48 s, near the
# laws' 0.44 s): a faster PD needs a larger torque jump at the step, which has content
# above the chattering cutoff in the step's window (at 10 rad/s, 0.96% of SMC's there).
OMEGA = 7.0
KP, KD = OMEGA ** 2, 2.0 * OMEGA


def model(q, dq, ia, ic):
    """H(q), and B(q) v1 + C(q) v2: the plant's equations (docs: the plant)."""
    s, c = np.sin(q[1]), np.cos(q[1])
    h = np.array([[ia * s * s + ic * c * c, 0.0, ic * c], [0.0, ia, 0.0], [ic * c, 0.0, ic]])
    a, b, g = dq
    v1 = np.array([a * b, a * g, b * g])
    v2 = np.array([a * a, b * b, g * g])
    bm = np.array([[2 * (ia - ic) * s * c, 0.0, -ic * s], [0.0, ic * s, 0.0], [-ic * s, 0.0, 0.0]])
    cm = np.array([[0.0, 0.0, 0.0], [(ic - ia) * s * c, 0.0, 0.0], [0.0, 0.0, 0.0]])
    return h, bm @ v1 + cm @ v2


def torque(q, dq, dist, target, ia, ic):
    h, bias = model(q, dq, ia, ic)
    return h @ (KD * (0.0 - dq) + KP * (target - q)) + bias - dist


def closed_loop(plant_params, target, lam, stop=cosim.STOP, step=cosim.STEP, parasitics=None):
    """The trace of cosim.closed_loop for the yardstick (S = de + lam e with the SMC's lam).
    parasitics: as in cosim.closed_loop (Gauss-Seidel): the yardstick then reads q, dq from
    the Sensor and its torque reaches the plant through the Actuator (tau: its torque,
    tau_in: the applied one); tau_dist stays the plant's true one."""
    n = round(stop / step)
    slaves = [Slave(cosim.fmu("SphericalMotor"), name="plant").start(plant_params or {})]
    try:
        plant = slaves[0]
        links = {}
        for name, params in (parasitics or {}).items():
            slaves.append(Slave(cosim.fmu(name), name=name.lower()).start(params))
            links[name] = cosim._through(slaves[-1], *cosim.PARASITIC_PORTS[name])
        sense = links.get("Sensor", (lambda x: x, None))[0]
        actuate = links.get("Actuator", (lambda x: x, None))[0]
        ia, ic = plant.get(["Ia", "Ic"])
        out = plant.vrs(cosim.PLANT_OUT)
        tau_in = plant.vrs(cosim.TAU)
        rows = np.empty((n + 1, 16))
        for k in range(n + 1):
            y = np.array(plant.get_real(out))
            meas = np.array(sense(list(y[:6])))
            tau = torque(meas[:3], meas[3:6], y[6:9], target, ia, ic)
            applied = actuate(list(tau))
            rows[k, 0], rows[k, 1:10], rows[k, 10:13], rows[k, 13:16] = k * step, y, tau, applied
            if k == n:
                break
            plant.set_real(tau_in, list(applied))
            plant.fmu.doStep(k * step, step)
            for _, do_step in links.values():
                do_step(k * step, step)
    finally:
        for s in slaves:
            s.close()
    e, de = rows[:, 1:4] - target, rows[:, 4:7]
    return {"time": rows[:, 0], "q": rows[:, 1:4], "dq": rows[:, 4:7], "tau_dist": rows[:, 7:10],
            "tau": rows[:, 10:13], "S": de + lam * e, "q_ref": np.tile(target, (n + 1, 1)),
            "tau_in": rows[:, 13:16]}
