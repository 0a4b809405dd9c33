"""Independent reference of the whole sampled-data closed loop of docs/spec.md section 5: the
numpy/scipy plant (plant_reference) and the numpy controllers (controller_reference),
written from the spec, not from the Rust code. At each t_k the controller samples (q, dq)
and its torque is held over [t_k, t_k + h) while the plant is integrated (DOP853)."""

import math

import numpy as np

import controller_reference as cref
import plant_reference as pref

PLANT_DEFAULTS = {"Ia": 0.010, "Ic": 0.016, "disturbance_std": 0.0, "disturbance_hold": 0.01,
                  "disturbance_seed": 2016, "disturbance_kind": 0, "disturbance_bandwidth": 2.0}


def run(law, plant_params=None, controller_params=None, stop=8.0, step=1e-3, progress=None):
    pp = dict(PLANT_DEFAULTS, **(plant_params or {}))
    cp = dict(cref.DEFAULTS, **(controller_params or {}))
    n = round(stop / step)
    x = np.array([0.0, math.pi / 4, 0.0, 0.0, 0.0, 0.0])
    integral = np.zeros(3)
    v = np.zeros(3)  # super-twisting's integral term, advanced at each sample (forward Euler)
    q_first = x[:3].copy()
    times, qs, taus = [], [], []
    for k in range(n + 1):
        t = k * step
        r = cref.reference(cp["reference"], t, cp, q_first, None)
        tau, e, S = cref.torque(law, cp, x[:3], x[3:], r, integral, v)
        times.append(t)
        qs.append(x[:3].copy())
        taus.append(tau)
        if k < n:
            x = pref.advance(x, t, t + step, tau, pp["Ia"], pp["Ic"], pp["disturbance_std"],
                             pp["disturbance_hold"], pp["disturbance_seed"], kind=pp["disturbance_kind"],
                             bandwidth=pp["disturbance_bandwidth"])
            integral = integral + e * step
            v = v - np.array(cp["k2"]) * cref.sign(S) * step
        if progress and k % 1000 == 0:
            progress(t)
    return np.array(times), np.array(qs), np.array(taus)
