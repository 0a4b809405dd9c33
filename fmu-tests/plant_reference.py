"""Independent reference of the SphericalMotor plant, written from docs/spec.md section 2 with
numpy and scipy (general linear solve of H, adaptive DOP853 at tight tolerance). It shares
no code with the Rust FMU; the tests compare the FMU against it."""

import math

import numpy as np
from scipy.integrate import solve_ivp

MASK64 = (1 << 64) - 1


def splitmix64(seed: int, m: int) -> int:
    z = (seed + (m + 1) * 0x9E3779B97F4A7C15) & MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return z ^ (z >> 31)


def uniform(seed: int, m: int) -> float:
    return (splitmix64(seed, m) >> 11) * 2.0**-53


def normal(seed: int, k: int, i: int) -> float:
    """n(k, i) with i = 1..3, as the spec numbers the axes."""
    j = 3 * k + (i - 1)
    return math.sqrt(-2.0 * math.log(1.0 - uniform(seed, 2 * j))) * math.cos(2.0 * math.pi * uniform(seed, 2 * j + 1))


def to_rounding(got, want, std) -> bool:
    """Equal up to rounding: the FMU's ln and cos come from the libm crate (laws/src/math.rs),
    Python's from the C library, and the two may round their last bit apart; through
    std * sqrt(-2 ln(1 - u)) * cos(2 pi u') that is a few ulps of std (16 eps std allowed)."""
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    return bool(np.all(np.abs(got - want) <= 16 * np.finfo(float).eps * std))


def disturbance(std: float, seed: int, k: int) -> np.ndarray:
    return np.array([std * normal(seed, k, i) for i in (1, 2, 3)])


def band_parameters(bandwidth: float, seed: int):
    """Frequencies and phases (3 axes x 8 sines) of the band-limited disturbance."""
    s = (seed + 0x5DEECE66D1CE4E5B) & MASK64
    m = [[2 * (8 * i + j) for j in range(8)] for i in range(3)]
    f = np.array([[bandwidth * (0.1 + 0.9 * uniform(s, k)) for k in row] for row in m])
    p = np.array([[2 * math.pi * uniform(s, k + 1) for k in row] for row in m])
    return f, p


def band_limited(std: float, bandwidth: float, seed: int, t) -> np.ndarray:
    """The band-limited disturbance at times t (rows) as the spec defines it: per axis 8
    sines, frequencies uniform in [0.1, 1) x bandwidth, phases uniform in [0, 2 pi), from
    splitmix64 seeded with seed + 0x5DEECE66D1CE4E5B, amplitude std sqrt(2/8)."""
    f, p = band_parameters(bandwidth, seed)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.sin(2 * math.pi * f[None] * t[:, None, None] + p[None]).sum(axis=2)
    return std * math.sqrt(2 / 8) * out


def matrices(Ia: float, Ic: float, beta: float):
    s, c = math.sin(beta), math.cos(beta)
    H = np.array([[Ia * s * s + Ic * c * c, 0.0, Ic * c], [0.0, Ia, 0.0], [Ic * c, 0.0, Ic]])
    B = np.array([[2.0 * (Ia - Ic) * s * c, 0.0, -Ic * s], [0.0, Ic * s, 0.0], [-Ic * s, 0.0, 0.0]])
    C = np.array([[0.0, 0.0, 0.0], [(Ic - Ia) * s * c, 0.0, 0.0], [0.0, 0.0, 0.0]])
    return H, B, C


def rhs(Ia, Ic, force):
    """The state derivative with `force` (N.m): a constant vector, or a function of time."""
    at = force if callable(force) else (lambda _t: force)

    def f(t, x):
        q, dq = x[:3], x[3:]
        H, B, C = matrices(Ia, Ic, q[1])
        v1 = np.array([dq[0] * dq[1], dq[0] * dq[2], dq[1] * dq[2]])
        v2 = dq * dq
        ddq = np.linalg.solve(H, at(t) - B @ v1 - C @ v2)
        return np.concatenate([dq, ddq])

    return f


def kinetic_energy(Ia, Ic, q, dq):
    s, c = math.sin(q[1]), math.cos(q[1])
    return 0.5 * Ia * (dq[1] ** 2 + dq[0] ** 2 * s * s) + 0.5 * Ic * (dq[2] + dq[0] * c) ** 2


def advance(x, t0, t1, tau, Ia=0.010, Ic=0.016, std=0.0, hold=0.01, seed=2016, rtol=1e-12, atol=1e-13,
            kind=0, bandwidth=2.0):
    """The state x = (q, dq) at t1 from t0 with the torque tau held, the disturbance
    switching at the boundaries k T inside the interval (kind 0, held) or the band-limited
    one as a function of time (kind 1)."""
    x = np.asarray(x, dtype=float)
    tau = np.asarray(tau, dtype=float)
    if kind == 1 and std > 0:
        f, p = band_parameters(bandwidth, seed)
        amp = std * math.sqrt(2 / 8)
        force = lambda t: tau + amp * np.sin(2 * math.pi * f * t + p).sum(axis=1)  # noqa: E731
        sol = solve_ivp(rhs(Ia, Ic, force), (t0, t1), x, method="DOP853", rtol=rtol, atol=atol)
        return sol.y[:, -1]
    points = [t0]
    if std > 0:
        k = math.floor(t0 / hold + 1e-9)
        while (k + 1) * hold < t1 - 1e-12:
            points.append((k + 1) * hold)
            k += 1
    points.append(t1)
    for a, b in zip(points[:-1], points[1:]):
        d = disturbance(std, seed, math.floor(a / hold + 1e-9)) if std > 0 else np.zeros(3)
        sol = solve_ivp(rhs(Ia, Ic, tau + d), (a, b), x, method="DOP853", rtol=rtol, atol=atol)
        x = sol.y[:, -1]
    return x


def simulate(times, torque, Ia=0.010, Ic=0.016, q0=(0.0, math.pi / 4, 0.0), dq0=(0.0, 0.0, 0.0),
             std=0.0, hold=0.01, seed=2016):
    """State (q, dq) at each of `times` when torque(t_k) is held on [t_k, t_k+1)."""
    x = np.concatenate([q0, dq0]).astype(float)
    out = [x.copy()]
    for t0, t1 in zip(times[:-1], times[1:]):
        x = advance(x, t0, t1, torque(t0), Ia, Ic, std, hold, seed)
        out.append(x.copy())
    return np.array(out)


def scripted_torque(t: float) -> np.ndarray:
    """The test torque: a new constant value every 50 ms."""
    k = math.floor(t / 0.05 + 1e-9)
    return np.array([0.02 * math.sin(1.3 * k + i) for i in range(3)])
