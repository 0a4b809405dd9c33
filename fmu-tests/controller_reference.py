"""Independent numpy reference of the controllers and the Mamdani engine, written
from docs/spec.md sections 3 and 4 (not from the Rust code): every rule of the table is evaluated
on the whole output grid, the way a textbook Mamdani system is defined."""

import math

import numpy as np

from plant_reference import matrices

# docs/spec.md section 4, transcribed as printed: rows de = P, Z, N; columns e = PB .. NB.
E_LABELS = ["PB", "PM", "PS", "Z", "NS", "NM", "NB"]
RULES = {
    "P": ["NB", "NB", "NB", "NB", "NM", "NS", "Z"],
    "Z": ["NB", "NM", "NS", "Z", "PS", "PM", "PB"],
    "N": ["Z", "PS", "PM", "PB", "PB", "PB", "PB"],
}
ORDER = ["NB", "NM", "NS", "Z", "PS", "PM", "PB"]  # k = 0..6


def tri(x, a, b, c):
    x = np.asarray(x, dtype=float)
    left = np.where((x > a) & (x <= b), (x - a) / (b - a), 0.0)
    right = np.where((x > b) & (x < c), (c - x) / (c - b), 0.0)
    return left + right


def mu_e(label, e):
    c = -0.1 + ORDER.index(label) / 30.0
    return float(tri(e, c - 1 / 30, c, c + 1 / 30))


def mu_de(label, de):
    return float({"N": tri(de, -2.0, -1.0, -0.2), "Z": tri(de, -0.8, 0.0, 0.8), "P": tri(de, 0.2, 1.0, 2.0)}[label])


def mu_out(label, u):
    c = -1.5 + 0.5 * ORDER.index(label)
    return tri(u, c - 0.5, c, c + 0.5)


def fuzzy(e, de, resolution=101):
    e = min(max(e, -0.1), 0.1)
    de = min(max(de, -1.0), 1.0)
    u = np.linspace(-1.5, 1.5, resolution)
    agg = np.zeros_like(u)
    for de_label, row in RULES.items():
        for e_label, out in zip(E_LABELS, row):
            w = min(mu_e(e_label, e), mu_de(de_label, de))
            agg = np.maximum(agg, np.minimum(w, mu_out(out, u)))
    total = agg.sum()
    return 0.0 if total == 0.0 else float((u * agg).sum() / total)


def reference(mode, t, p, q_first, external):
    if mode == 0:
        return [np.asarray(x, dtype=float) for x in external]
    if mode == 1:
        q = np.array(p["step_target"]) if t >= p["step_time"] else np.asarray(q_first, dtype=float)
        return q, np.zeros(3), np.zeros(3)
    w = 2 * math.pi * p["sine_frequency"]
    a = np.array(p["sine_amplitude"])
    return (np.array(p["sine_offset"]) + a * math.sin(w * t), a * w * math.cos(w * t),
            -a * w * w * math.sin(w * t))


def sign(x):
    return np.sign(x)  # sign(0) = 0


def torque(law, p, q, dq, r, integral, v=None):
    """tau of `law` ('SMC', 'SaturationSMC', 'PDParallelSMC', 'FuzzySMC', 'SuperTwistingSMC'
    with its integral term v) and (e, S)."""
    q, dq = np.asarray(q, float), np.asarray(dq, float)
    q_ref, dq_ref, ddq_ref = r
    lam = np.array(p["lambda"])
    e, de = q - q_ref, dq - dq_ref
    S = de + lam * e
    acc = ddq_ref - lam * de
    if p["surface"] == 2:
        S = S + lam**2 / 4 * integral
        acc = acc - lam**2 / 4 * e
    H, B, C = matrices(p["Ia_hat"], p["Ic_hat"], q[1])
    v1 = np.array([dq[0] * dq[1], dq[0] * dq[2], dq[1] * dq[2]])
    tau_eq = H @ acc + B @ v1 + C @ (dq * dq)
    if law == "SMC":
        tau = tau_eq - np.array(p["K"]) * sign(S)
    elif law == "SaturationSMC":
        tau = tau_eq - np.array(p["K"]) * np.clip(S / np.array(p["phi"]), -1, 1)
    elif law == "SuperTwistingSMC":
        tau = tau_eq - np.array(p["k1"]) * np.sqrt(np.abs(S)) * sign(S) + v
    elif law == "PDParallelSMC":
        tau = tau_eq - np.array(p["Ka"]) * sign(S) - np.array(p["Kb"]) * S
    else:
        F = np.array([fuzzy(p["Ge"] * e[i], p["Gde"] * de[i], p["fuzzy_resolution"]) for i in range(3)])
        tau = (tau_eq if p["use_equivalent"] else 0.0) - np.array(p["Ka"]) * sign(S) + np.array(p["Kf"]) * F
    tau_max = np.array(p["tau_max"])
    tau = np.where(tau_max > 0, np.clip(tau, -tau_max, tau_max), tau)
    return tau, e, S


DEFAULTS = {
    "lambda": [5.0] * 3, "Ia_hat": 0.010, "Ic_hat": 0.016, "surface": 1, "tau_max": [0.0] * 3,
    "reference": 1, "step_target": [1.0, math.pi / 4 + 1, 1.0], "step_time": 0.0,
    "sine_offset": [0.0, math.pi / 4, 0.0], "sine_amplitude": [0.5] * 3, "sine_frequency": 0.5,
    "K": [1.0] * 3, "phi": [0.5] * 3, "Ka": [0.1] * 3, "Kb": [0.2] * 3, "Kf": [0.75] * 3,
    "Ge": 1.0, "Gde": 1.0, "use_equivalent": False, "fuzzy_resolution": 101,
    "k1": [0.74] * 3, "k2": [16.6] * 3,
}
