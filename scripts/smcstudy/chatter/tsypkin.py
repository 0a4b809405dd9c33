"""The exact symmetric limit cycles of the sampled relay loop (Tsypkin's method for discrete
relay systems), one axis near the target, as the co-simulation runs it: at each
communication point t_k the controller reads e_k, de_k and commands c_k = -J lambda de_k +
u_k with u_k = -K sign(S_k), S_k = de_k + lambda e_k; the Actuator (delay m h, then order
first-order lags of time constant mu) integrates c held over the step; the plant holds the
Actuator's output at t_k over the step (J e'' = tau_k). That loop is linear between the relay's
switchings, so x_{k+1} = A x_k + B u_k exactly (the lags by the matrix exponential).

A symmetric cycle of period 2N steps (u = -K for N steps, then +K for N) is the
antiperiodic solution x_{k+N} = -x_k of that recursion, (I + A^N) x_0 = K sum_j A^(N-1-j) B,
and it exists exactly when S_j > 0 on its first N samples (the relay's sign then agrees with
u). Several N can qualify: those cycles coexist, and which one a run settles on depends on
where it starts. Frequency 1 / (2 N h); amplitudes: the first harmonic of the sampled S and
of the applied torque over the period (what harmonic.dominant measures)."""

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

N_MAX = 250  # half-periods tried: cycles down to 1 / (2 N_MAX h) (2 Hz at h = 1 ms)


@dataclass(frozen=True)
class Cycle:
    """One exact cycle: its half-period N [steps], frequency [Hz], first-harmonic amplitudes
    of S [rad/s] and of the applied torque [N.m]."""
    half_period: int
    frequency: float
    amplitude_S: float
    amplitude_torque: float


def system(J, lam, h, mu, order=2, delay_steps=0, substeps=1):
    """(A, B, S row, torque row) of the sampled loop with the equivalent term's feedback
    closed; the state: e, de, the lags' states (the last is the applied torque), and the
    m = delay_steps commands in the Actuator's delay line (newest first). substeps N: plant
    and Actuator exchange N times per controller step (the plant holds the torque over h / N)."""
    m, n = delay_steps, 2 + order + delay_steps
    d = h / substeps
    # The lags over one substep with their input held: exact, by the matrix exponential.
    lag = np.zeros((order + 1, order + 1))
    for i in range(order):
        lag[i, i] = -1.0 / mu
        lag[i, i - 1 if i else order] = 1.0 / mu  # input: the command (column `order`), then the previous lag
    step = expm(lag * d)
    tau = 1 + order  # index of the applied torque
    # Plant and lags over one substep, with the Actuator's input r held: x <- P x + g r.
    P, g = np.zeros((tau + 1, tau + 1)), np.zeros(tau + 1)
    P[0, 0], P[0, 1], P[0, tau] = 1.0, d, d * d / (2 * J)
    P[1, 1], P[1, tau] = 1.0, d / J
    P[2:, 2:], g[2:] = step[:order, :order], step[:order, order]
    Pn, gn = np.eye(tau + 1), np.zeros(tau + 1)
    for _ in range(substeps):
        Pn, gn = P @ Pn, P @ gn + g
    A, Bc = np.zeros((n, n)), np.zeros(n)
    A[:tau + 1, :tau + 1] = Pn
    if m == 0:
        Bc[:tau + 1] = gn  # the lags take this step's command
    else:
        A[:tau + 1, 2 + order + m - 1] = gn  # the oldest command in the line
        Bc[2 + order] = 1.0  # the newest
        for i in range(1, m):
            A[2 + order + i, 2 + order + i - 1] = 1.0
    F = np.zeros(n)
    F[1] = -J * lam  # c_k = -J lambda de_k + u_k
    S = np.zeros(n)
    S[0], S[1] = lam, 1.0
    T = np.zeros(n)
    T[tau] = 1.0
    return A + np.outer(Bc, F), Bc, S, T


def cycles(J, lam, h, K, mu, order=2, delay_steps=0, n_max=N_MAX, substeps=1):
    """Every symmetric cycle of half-period 1..n_max steps that exists, by increasing N."""
    A, B, S, T = system(J, lam, h, mu, order, delay_steps, substeps)
    n = len(B)
    out = []
    power = np.eye(n)  # A^N
    forced = np.zeros(n)  # sum_j A^(N-1-j) B
    for N in range(1, n_max + 1):
        forced = A @ forced + B
        power = A @ power
        try:
            x = np.linalg.solve(np.eye(n) + power, K * forced)
        except np.linalg.LinAlgError:
            continue
        states = [x]
        for _ in range(N - 1):
            states.append(A @ states[-1] - K * B)
        X = np.array(states)
        s = X @ S
        if np.all(s > 0):
            rot = np.exp(-1j * math.pi * np.arange(N) / N)
            out.append(Cycle(N, 1.0 / (2 * N * h), 2.0 / N * abs(np.sum(s * rot)),
                             2.0 / N * abs(np.sum((X @ T) * rot))))
    return out


def nearest(found, frequency):
    """The cycle of `found` nearest `frequency` in log, or None."""
    ok = [c for c in found if frequency > 0]
    return min(ok, key=lambda c: abs(math.log(c.frequency / frequency))) if ok else None
