"""Independent references of the Actuator and Sensor FMUs, written from docs/spec.md
section 6 (not from the Rust code). The actuator's lags are integrated by the matrix
exponential of an augmented state-space system (scipy.linalg.expm, exact for a
piecewise-linear input), where the FMU uses closed forms; the sensor is transcribed in
numpy."""

import math

import numpy as np
from scipy.linalg import expm

from plant_reference import normal

RATE_STREAM = 0x3C6EF372FE94F82B


def lag_matrices(order, mu):
    """State space of 1/(mu s + 1)^order: x' = A x + b r, y = x[-1]."""
    A = -np.eye(order) / mu
    for i in range(1, order):
        A[i, i - 1] = 1.0 / mu
    b = np.zeros(order)
    b[0] = 1.0 / mu
    return A, b


def advance_linear(A, b, x, r0, slope, dt):
    """x after dt with input r(t) = r0 + slope t: expm of [[A, b, 0], [0, 0, 1], [0, 0, 0]]."""
    n = len(x)
    M = np.zeros((n + 2, n + 2))
    M[:n, :n], M[:n, n], M[n, n + 1] = A, b, 1.0
    z = expm(M * dt) @ np.concatenate([x, [r0, slope]])
    return z[:n]


def limiter_pieces(start, end, r, u, rate):
    """The slew-rate limiter on [start, end) toward u from r: (t0, t1, r0, slope) pieces."""
    if rate == 0.0:
        return [(start, end, u, 0.0)], u
    reach = start + abs(u - r) / rate
    if reach >= end:
        slope = math.copysign(rate, u - r)
        return [(start, end, r, slope)], r + slope * (end - start)
    slope = math.copysign(rate, u - r) if u != r else 0.0
    return [(start, reach, r, slope), (reach, end, u, 0.0)], u


def actuator(times, cmd, order=2, mu=0.002, delay=0.0, tau_limit=0.0, rate=0.0):
    """Applied torque (one axis) at times[k], k = 0..n, for cmd[k] held over [t_k, t_k+1)
    (cmd has n values). Before the start the command is 0 and the actuator at rest."""
    times = np.asarray(times, float)
    limited = [min(max(c, -tau_limit), tau_limit) if tau_limit > 0 else c for c in cmd]
    switch = times[:-1] + delay  # the delayed command is limited[j] from switch[j] on

    def command(t):
        j = int(np.searchsorted(switch, t + 1e-12, side="right")) - 1
        return limited[j] if j >= 0 else 0.0

    if mu == 0 and rate == 0:
        return np.array([command(t) for t in times])  # no state between command and torque
    grid = sorted(set(times) | {s for s in switch if times[0] < s < times[-1]})
    A, b = lag_matrices(order, mu) if mu > 0 else (None, None)
    x, r, out = np.zeros(order), 0.0, {times[0]: 0.0}
    for t0, t1 in zip(grid[:-1], grid[1:]):
        pieces, r = limiter_pieces(t0, t1, r, command(t0), rate)
        for a, c, r0, slope in pieces:
            x = advance_linear(A, b, x, r0, slope, c - a) if mu > 0 else np.full(order, r0 + slope * (c - a))
        out[t1] = x[-1]
    return np.array([out[t] for t in times])


def quantize(x, counts):
    if counts == 0:
        return x
    d = 2 * math.pi / counts
    return math.floor(x / d + 0.5) * d if x >= 0 else -math.floor(-x / d + 0.5) * d


def sensor(times, q, dq, counts=4096, noise_q=0.0, noise_dq=0.0, seed=1, delay=0, velocity=1, filter=0.002):
    """What the sensor reports at each times[n] for the rotor's q[n], dq[n] (n x 3 each)."""
    meas = []
    last_q, last_t, f = None, None, np.zeros(3)
    for n, t in enumerate(times):
        qm = np.array([quantize(q[n][i], counts) + noise_q * normal(seed, n, i + 1) for i in range(3)])
        if velocity == 0:
            dm = np.array([dq[n][i] + noise_dq * normal((seed + RATE_STREAM) % 2**64, n, i + 1) for i in range(3)])
        elif n == 0:
            dm = np.zeros(3)
        else:
            h = t - last_t
            a = 1.0 - math.exp(-h / filter) if filter > 0 else 1.0
            f = f + a * ((qm - last_q) / h - f)
            dm = f.copy()
        meas.append(np.concatenate([qm, dm]))
        last_q, last_t = qm, t
    return np.array([meas[max(n - delay, 0)] for n in range(len(times))])
