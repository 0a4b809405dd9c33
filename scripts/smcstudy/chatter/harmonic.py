"""The measured limit cycle of a closed-loop signal: its dominant frequency and the
amplitude of its first harmonic there (what the describing function predicts), by a
projection on exp(-j w t) whose w is refined to the largest projection."""

import math

import numpy as np
from scipy.optimize import minimize_scalar


def projection(x, t, w):
    """(2 / N) |sum x_k exp(-j w t_k)|: the amplitude of a sinusoid of frequency w in x."""
    return 2.0 * abs(np.sum(x * np.exp(-1j * w * t))) / len(x)


def dominant(t, x, low=1.0):
    """(frequency [Hz], first-harmonic amplitude) of x(t) after its mean is removed: the
    periodogram's largest peak above `low` Hz, its frequency refined to the maximum of the
    projection within one bin."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    x = x - x.mean()
    n, dt = len(x), t[1] - t[0]
    spectrum = np.abs(np.fft.rfft(x * np.hanning(n)))
    f = np.fft.rfftfreq(n, dt)
    spectrum[f < low] = 0.0
    k = int(np.argmax(spectrum))
    if spectrum[k] == 0.0:
        return 0.0, 0.0
    df = f[1]
    lo, hi = max(f[k] - df, low), min(f[k] + df, 0.5 / dt)
    best = minimize_scalar(lambda fr: -projection(x, t, 2 * math.pi * fr), bounds=(lo, hi),
                           method="bounded", options={"xatol": 1e-9})
    return float(best.x), projection(x, t, 2 * math.pi * best.x)


# A signal is one tone when its sub-windows agree: frequency within TONE_F, amplitude within TONE_A.
TONE_F, TONE_A = 0.01, 0.05


def steady(t, x, parts=3, low=1.0):
    """(frequency [Hz], first-harmonic amplitude, one tone) of x(t) measured so that the
    window does not move it: the dominant frequency and amplitude of each of `parts` equal
    sub-windows, their medians, and whether they agree (frequencies within TONE_F, amplitudes
    within TONE_A of the medians): a signal with two coexisting or beating tones does not."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    n = len(x) // parts
    found = [dominant(t[i * n:(i + 1) * n], x[i * n:(i + 1) * n], low) for i in range(parts)]
    f = float(np.median([a for a, _ in found]))
    a = float(np.median([b for _, b in found]))
    one = f > 0 and a > 0 and all(abs(fi / f - 1) <= TONE_F and abs(ai / a - 1) <= TONE_A for fi, ai in found)
    return f, a, bool(one)
