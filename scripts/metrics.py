"""The comparison metrics of SPEC section 5, from a closed-loop trace."""

import numpy as np
from scipy import signal

# The step response is measured over [0, STEP_WINDOW); after it the error is the response
# to the model mismatch and the disturbance (rms_error_late).
STEP_WINDOW = 2.0
HF_CUTOFF = 50.0


def rise_time(t, y, y0, y1, lo=0.1, hi=0.9):
    """10-90% rise time of y from y0 towards y1 (first crossings); nan if never reached."""
    f = (y - y0) / (y1 - y0)
    above_lo, above_hi = np.nonzero(f >= lo)[0], np.nonzero(f >= hi)[0]
    if len(above_lo) == 0 or len(above_hi) == 0:
        return float("nan")
    return float(t[above_hi[0]] - t[above_lo[0]])


def hf_rms(x, dt, cutoff=HF_CUTOFF, segment=1.0):
    """RMS of the part of x above `cutoff` Hz, from Welch's power spectral density
    (segments of `segment` s, half overlapping, each linearly detrended and Hann-windowed,
    so a slow trend or a non-periodic end does not leak into the high band). x: one signal,
    or one per column (an array of RMS values then)."""
    x = np.asarray(x)
    nperseg = min(len(x), int(round(segment / dt)))
    f, pxx = signal.welch(x, fs=1.0 / dt, window="hann", nperseg=nperseg, detrend="linear",
                          scaling="density", axis=0)
    df = f[1] - f[0]
    rms = np.sqrt(np.sum(pxx[f >= cutoff], axis=0) * df)
    return float(rms) if x.ndim == 1 else rms


def compute(r, target, hf_from=1.0, settle_from=STEP_WINDOW):
    t, q, tau = r["time"], r["q"], r["tau"]
    dt = t[1] - t[0]
    duration = t[-1] - t[0]
    q0 = q[0]
    e = q - target
    rise = [rise_time(t, q[:, i], q0[i], target[i]) for i in range(3)]
    step = target - q0
    early = t < settle_from - 1e-12
    overshoot = [max(0.0, float(np.max((q[early, i] - target[i]) * np.sign(step[i])))) / abs(step[i]) * 100
                 for i in range(3)]
    late = t >= settle_from - 1e-12
    hf = t >= hf_from - 1e-12
    return {
        "rise_time_1": rise[0], "rise_time_2": rise[1], "rise_time_3": rise[2],
        "rise_time_mean": float(np.mean(rise)),
        "overshoot_pct": float(max(overshoot)),
        "rms_error": float(np.sqrt(np.mean(e ** 2))),
        "rms_error_late": float(np.sqrt(np.mean(e[late] ** 2))),
        "peak_torque": float(np.max(np.abs(tau))),
        "chattering_tv": float(np.sum(np.abs(np.diff(tau, axis=0))) / duration),
        "hf_torque_rms": float(np.sqrt(np.mean(hf_rms(tau[hf], dt) ** 2))),
    }


COLUMNS = [
    ("rise_time_mean", "rise 10-90%, mean of axes [s]", "{:.3f}"),
    ("overshoot_pct", f"overshoot of the step, 0-{STEP_WINDOW:g} s, worst axis [%]", "{:.2f}"),
    ("rms_error", "RMS e 0-8 s [rad]", "{:.4f}"),
    ("rms_error_late", f"RMS e {STEP_WINDOW:g}-8 s [rad]", "{:.2e}"),
    ("peak_torque", "peak abs(tau) [N.m]", "{:.3f}"),
    ("chattering_tv", "chattering TV [N.m/s]", "{:.1f}"),
    ("hf_torque_rms", f"tau RMS > {HF_CUTOFF:g} Hz, Welch [N.m]", "{:.2e}"),
]
