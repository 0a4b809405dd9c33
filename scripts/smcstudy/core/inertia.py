"""The plant's inertia matrix H(q) (docs/spec.md, the plant) and its smallest eigenvalue, in
closed form: the sampled-data bound of a law's linear gain is 2 lambda_min(H) / h."""

import math

import numpy as np


def lambda_min(ia, ic, beta):
    """Smallest eigenvalue of H = [[Ia s^2 + Ic c^2, 0, Ic c], [0, Ia, 0], [Ic c, 0, Ic]]
    (s, c of beta; beta may be an array): min(Ia, the alpha-gamma block's smaller one)."""
    s, c = np.sin(beta), np.cos(beta)
    a = ia * s * s + ic * c * c
    half = 0.5 * (a + ic)
    det = ia * ic * s * s  # of the alpha-gamma block
    small = det / (half + np.sqrt(np.maximum(half * half - det, 0.0)))  # the smaller root, no cancellation
    return np.minimum(ia, small)


def gain_bound(ia, ic, beta, step):
    """The largest linear (velocity) gain a sample-and-hold loop at `step` keeps stable on
    the axis of least inertia: K h < 2 lambda_min(H)."""
    return 2.0 * float(np.min(lambda_min(ia, ic, beta))) / step


def nominal_bound(nominal, beta0, step):
    return gain_bound(nominal["Ia"], nominal["Ic"], beta0, step) if math.isfinite(beta0) else math.inf
