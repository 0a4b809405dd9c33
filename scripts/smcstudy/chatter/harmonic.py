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
