"""The describing-function (harmonic balance) prediction of the chattering limit cycle.

Near the sliding set the equivalent term cancels the rotor's coupling terms and leaves its
linear velocity feedback -J lambda de, so from the switching torque u to S the loop of one
axis is (docs/chattering.md):

    W(s) = A(s) Z(s) (s + lambda) / (J s (s + lambda A(s) Z(s)))

with A(s) = exp(-s delay) / (mu s + 1)^order the actuator, Z(s) = exp(-s holds h / 2) the
loop's sample-and-holds (each one's first-order delay, h / 2), and J the inertia the axis sees (below). A co-simulated loop with an Actuator FMU has
two holds: the controller holds its command over the step, and the plant holds the
actuator's output, which it receives only at the communication points. The axes are coupled through H^-1 (dS/dt = H^-1 u at high frequency), and the phase
of W does not depend on J: every axis has the same phase crossover, and the cycles lock in
phase. A relay's first harmonic does not depend on its input's amplitude, so axis i then
sees J_i = 1 / sum_j abs((H^-1)_ij) exactly (for equal gains; an approximation for the
other laws). The linear loop of a boundary layer first turns unstable in H^-1's largest
mode: its largest phi uses J = 1 / rho, rho the largest eigenvalue of H^-1's block of
coupled axes. Harmonic balance: W(j w) N(a, w) = -1, with N the
switching law's describing function at amplitude a of S:
- sign (SMC): N = 4 K / (pi a), real: the cycle is at the phase crossover arg W = -pi;
- saturation: N = (2 K / (pi phi)) (asin(phi / a) + (phi / a) sqrt(1 - (phi / a)^2)) for
  a > phi, K / phi below; a cycle needs K |W(j w_pi)| / phi > 1, so the largest phi with a
  cycle is K |W(j w_pi)|;
- super-twisting: N = 1.1128 k1 / sqrt(a) - j 4 k2 / (pi a w) (Boiko and Fridman's
  analysis of continuous sliding-mode controllers; 1.1128 = (2 / pi) B(5/4, 1/2))."""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, fsolve
from scipy.special import beta as beta_fn

# First-harmonic gain of |x|^(1/2) sgn(x) for x = a sin(theta): ST_GAIN a^(1/2).
ST_GAIN = (2.0 / math.pi) * beta_fn(1.25, 0.5)


@dataclass(frozen=True)
class Loop:
    """One axis near the target: inertia J [kg.m2], lambda [1/s], the communication step h
    [s], the number of sample-and-holds in the loop, and the actuator (order, mu [s],
    delay [s])."""
    J: float
    lam: float
    h: float
    order: int = 2
    mu: float = 0.0
    delay: float = 0.0
    holds: int = 1

    def actuator(self, w):
        s = 1j * w
        return np.exp(-s * self.delay) / (self.mu * s + 1.0) ** self.order

    def W(self, w):
        s = 1j * w
        az = self.actuator(w) * np.exp(-s * self.holds * self.h / 2.0)
        return az * (s + self.lam) / (self.J * s * (s + self.lam * az))

    def torque(self, w, first_harmonic):
        """The applied torque's amplitude: the switching term's first harmonic through the
        actuator (the equivalent term's share, J lambda de, is left out)."""
        return abs(self.actuator(w)) * first_harmonic


@dataclass(frozen=True)
class Cycle:
    """A predicted limit cycle: frequency [Hz], first-harmonic amplitudes of S [rad/s] and of
    the applied torque [N.m]."""
    frequency: float
    amplitude_S: float
    amplitude_torque: float


def phase_crossover(loop):
    """The lowest w below the Nyquist limit pi / h (h = 0: 1e6) where arg W(j w) = -pi, or None."""
    w = np.geomspace(1e-2, math.pi / loop.h if loop.h > 0 else 1e6, 4000)
    phase = np.unwrap(np.angle(loop.W(w)))
    f = phase + math.pi
    idx = np.nonzero((f[:-1] > 0) & (f[1:] <= 0))[0]
    if len(idx) == 0:
        return None
    i = idx[0]

    def g(x):
        # The unwrapped phase near w[i]: the principal angle shifted by the same multiple of 2 pi.
        p = np.angle(loop.W(x))
        return p + 2 * math.pi * round((phase[i] - p) / (2 * math.pi)) + math.pi
    return brentq(g, w[i], w[i + 1], xtol=1e-12)


def relay(loop, K):
    w = phase_crossover(loop)
    if w is None:
        return None
    a = 4.0 * K * abs(loop.W(w)) / math.pi
    return Cycle(w / (2 * math.pi), a, loop.torque(w, 4.0 * K / math.pi))


def saturation_gain(a, K, phi):
    if a <= phi:
        return K / phi
    r = phi / a
    return 2.0 * K / (math.pi * phi) * (math.asin(r) + r * math.sqrt(1.0 - r * r))


def largest_phi(loop, K):
    """The largest boundary-layer thickness at which the DF predicts a cycle."""
    w = phase_crossover(loop)
    return None if w is None else K * abs(loop.W(w))


def saturation(loop, K, phi):
    w = phase_crossover(loop)
    if w is None or phi >= K * abs(loop.W(w)):
        return None
    m = abs(loop.W(w))
    a = brentq(lambda a: saturation_gain(a, K, phi) * m - 1.0, phi * (1 + 1e-12), 1e6 * phi + 1e3, xtol=1e-14)
    return Cycle(w / (2 * math.pi), a, loop.torque(w, a * saturation_gain(a, K, phi)))


def super_twisting(loop, k1, k2):
    """Solves W(j w) N(a, w) = -1 for (a, w) from the relay-like start at the phase crossover."""
    w0 = phase_crossover(loop)
    if w0 is None:
        return None

    def balance(x):
        a, w = math.exp(x[0]), math.exp(x[1])
        n = ST_GAIN * k1 / math.sqrt(a) - 1j * 4.0 * k2 / (math.pi * a * w)
        r = loop.W(w) * n + 1.0
        return [r.real, r.imag]
    a0 = (ST_GAIN * k1 * abs(loop.W(w0))) ** 2
    x, info, ok, _ = fsolve(balance, [math.log(a0), math.log(w0)], full_output=True, xtol=1e-13)
    if ok != 1 or max(abs(v) for v in info["fvec"]) > 1e-9:
        return None
    a, w = math.exp(x[0]), math.exp(x[1])
    n = ST_GAIN * k1 / math.sqrt(a) - 1j * 4.0 * k2 / (math.pi * a * w)
    return Cycle(w / (2 * math.pi), a, loop.torque(w, abs(n) * a))
