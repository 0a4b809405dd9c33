"""The comparison metrics (docs of the study: the metrics), from a closed-loop trace.

Chattering is the torque's content above CHATTER_CUTOFF: the part of the torque that no
task of this study needs. The band-limited disturbance (2 Hz) and the step's smooth
response have no power there, so a controller that applies exactly the torque the task
needs (the ComputedTorque yardstick) scores near zero. It is measured apart in the step's
transient [0, STEP_WINDOW) and in the steady state [STEP_WINDOW, end]: the whole record is
filtered once and the filtered torque cut to each window afterwards (a window filtered on
its own would put its edges' transients into the band; the band-limited disturbance alone
scored 1.68e-4 N.m that way, against 1.9e-5 filtered whole: docs/spec.md, the metrics).

Sums are exactly rounded (native.fsum: math.fsum's result at C speed, so independent of
NumPy's SIMD summation order), and a row is written at SIGNIFICANT digits (resolved()): the
same run gives the same bytes on any x86_64 CPU, whatever the libraries' CPU dispatch does
to the last bits."""

import functools
import math

import numpy as np
from scipy import signal

from smcstudy import native

# The step response is measured over [0, STEP_WINDOW); after it the error is the response
# to the model mismatch and the disturbance (rms_error_late).
STEP_WINDOW = 2.0
# Chattering band: torque content above this [Hz] (5x the band-limited disturbance's 2 Hz).
CHATTER_CUTOFF = 10.0
# Order of the zero-phase Butterworth high-pass (applied forward and backward).
CHATTER_ORDER = 4
# Tracking: every axis within TRACK_TOL of the target over the last TRACK_WINDOW seconds.
TRACK_TOL = 0.05
TRACK_WINDOW = 1.0
# Significant digits of every metric in a results table: the last bits of the filter's
# coefficients and initial state depend on the CPU's code paths (about 1e-13 relative was
# seen between two CPUs); 5 digits resolve every comparison the study makes.
SIGNIFICANT = 5


def rise_time(t, y, y0, y1, lo=0.1, hi=0.9):
    """10-90% rise time of y from y0 towards y1 (first crossings); nan if never reached."""
    f = (y - y0) / (y1 - y0)
    above_lo, above_hi = np.nonzero(f >= lo)[0], np.nonzero(f >= hi)[0]
    if len(above_lo) == 0 or len(above_hi) == 0:
        return float("nan")
    return float(t[above_hi[0]] - t[above_lo[0]])


def highpass(x, dt, cutoff=CHATTER_CUTOFF):
    """The part of x (samples along axis 0) above `cutoff` Hz: a Butterworth high-pass run
    forward and backward (zero phase, so a switching pattern keeps its shape), the ends
    padded by odd reflection so a smooth signal's ends add no step. scipy's sosfiltfilt,
    step for step (the same calls, so the same bits: fmu-tests/test_metrics.py), with the
    filter's initial state made once per design rather than once per call."""
    sos, zi, edge = _design(cutoff, dt)
    x = np.asarray(x, dtype=float)
    if x.shape[0] <= edge:  # too short to pad: sosfiltfilt's own error
        return signal.sosfiltfilt(sos, x, axis=0)
    ext = np.concatenate((2 * x[:1] - x[edge:0:-1], x, 2 * x[-1:] - x[-2:-(edge + 2):-1]), axis=0)
    state = zi.reshape(zi.shape + (1,) * (x.ndim - 1))
    y, _ = signal.sosfilt(sos, ext, axis=0, zi=state * ext[:1])
    y, _ = signal.sosfilt(sos, y[::-1], axis=0, zi=state * y[-1:])
    return y[::-1][edge:-edge]


@functools.lru_cache(maxsize=16)
def _design(cutoff, dt):
    """(sections, their steady initial state per unit input, sosfiltfilt's default pad
    length): designed once per cutoff and step (a sweep filters thousands of runs at one step)."""
    sos = signal.butter(CHATTER_ORDER, cutoff, btype="highpass", fs=1.0 / dt, output="sos")
    ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    return sos, signal.sosfilt_zi(sos), 3 * ntaps


def rms(x):
    """Root mean square of all of x, by an exactly rounded sum."""
    x = np.asarray(x, dtype=float).ravel()
    return math.sqrt(native.fsum(x * x) / x.size)


def total_variation(x, dt):
    """Total variation of x (samples along axis 0) summed over columns, per second."""
    x = np.asarray(x, dtype=float)
    return native.fsum(np.abs(np.diff(x, axis=0))) / (dt * (len(x) - 1))


def band_stats(hp, dt):
    """(RMS [N.m], total variation rate [N.m/s]) of an already high-passed torque: the RMS
    over samples and axes (root of the axes' mean square), the total variation summed over
    the axes and divided by the window's length."""
    return rms(hp), total_variation(hp, dt)


def chattering(tau, dt, cutoff=CHATTER_CUTOFF):
    """band_stats of tau's content above `cutoff`, tau filtered as one record."""
    return band_stats(highpass(tau, dt, cutoff), dt)


def rate_rms(tau, dt, late):
    """RMS over the samples in `late` and the axes of the torque's rate, by differences
    [N.m/s]: an actuator-wear figure, of all the torque's content."""
    return rms(np.diff(np.asarray(tau, dtype=float), axis=0)[late[1:]] / dt)


def resolved(value):
    """`value` at SIGNIFICANT digits (decimal rounding of its shortest repr: exact and the
    same everywhere); nan and non-floats as they are."""
    if isinstance(value, float) and math.isfinite(value):
        return float(f"{value:.{SIGNIFICANT}g}")
    return value


def resolved_row(row):
    return {k: resolved(v) for k, v in row.items()}


def hf_rms(x, dt, cutoff=CHATTER_CUTOFF, segment=1.0):
    """RMS of the part of x above `cutoff` Hz from Welch's power spectral density (segments
    of `segment` s, half overlapping, linearly detrended, Hann-windowed): a second method
    for the chattering RMS, by the spectrum instead of a filter. x: one signal, or one per
    column (an array of RMS values then)."""
    x = np.asarray(x)
    nperseg = min(len(x), int(round(segment / dt)))
    f, pxx = signal.welch(x, fs=1.0 / dt, window="hann", nperseg=nperseg, detrend="linear",
                          scaling="density", axis=0)
    df = f[1] - f[0]
    rms = np.sqrt(np.sum(pxx[f >= cutoff], axis=0) * df)
    return float(rms) if x.ndim == 1 else rms


def tracked(t, q, target):
    """Whether every axis stays within TRACK_TOL of the target over the last TRACK_WINDOW."""
    last = t >= t[-1] - TRACK_WINDOW - 1e-12
    return bool(np.all(np.abs(q[last] - target) < TRACK_TOL))


def compute(r, target, settle_from=STEP_WINDOW):
    t, q, tau = r["time"], r["q"], r["tau"]
    dt = t[1] - t[0]
    q0 = q[0]
    e = q - target
    rise = [rise_time(t, q[:, i], q0[i], target[i]) for i in range(3)]
    step = target - q0
    early = t < settle_from - 1e-12
    overshoot = [max(0.0, float(np.max((q[early, i] - target[i]) * np.sign(step[i])))) / abs(step[i]) * 100
                 for i in range(3)]
    late = ~early
    hp = highpass(tau, dt)  # the whole record, cut to the windows afterwards
    rms_late, tv_late = band_stats(hp[late], dt)
    rms_step, tv_step = band_stats(hp[early], dt)
    return {
        "rise_time_1": rise[0], "rise_time_2": rise[1], "rise_time_3": rise[2],
        "rise_time_mean": math.fsum(rise) / 3,
        "overshoot_pct": float(max(overshoot)),
        "rms_error": rms(e),
        "rms_error_late": rms(e[late]),
        "peak_torque": float(np.max(np.abs(tau))),
        "chattering_rms": rms_late,
        "chattering_tv": tv_late,
        "chattering_rms_step": rms_step,
        "chattering_tv_step": tv_step,
        "torque_tv": native.fsum(np.abs(np.diff(tau[late], axis=0))) / (t[-1] - t[late][0]),
    }


def floor(tau_dist, dt, settle_from=STEP_WINDOW):
    """The metric's floor: the chattering figures (RMS, TV; steady window) of the torque that
    only cancels the disturbance, -tau_dist: what a law that adds no chattering scores."""
    t = np.arange(len(tau_dist)) * dt
    late = t >= settle_from - 1e-12
    return band_stats(highpass(-np.asarray(tau_dist), dt)[late], dt)


def window(late=True, stop=8.0):
    return f"{STEP_WINDOW:g}-{stop:g} s" if late else f"0-{STEP_WINDOW:g} s"


CHATTERING = ["chattering_rms", "chattering_tv", "chattering_rms_step", "chattering_tv_step"]
COLUMNS = [
    ("rise_time_mean", "rise 10-90%, mean of axes [s]", "{:.3f}"),
    ("overshoot_pct", f"overshoot of the step, {window(False)}, worst axis [%]", "{:.2f}"),
    ("rms_error", "RMS e 0-8 s [rad]", "{:.4f}"),
    ("rms_error_late", f"RMS e {window()} [rad]", "{:.2e}"),
    ("peak_torque", "peak abs(tau) [N.m]", "{:.3f}"),
    ("chattering_rms", f"chattering: tau RMS > {CHATTER_CUTOFF:g} Hz, {window()} [N.m]", "{:.2e}"),
    ("chattering_tv", f"chattering: TV of tau > {CHATTER_CUTOFF:g} Hz, {window()} [N.m/s]", "{:.3g}"),
    ("chattering_rms_step", f"chattering: tau RMS > {CHATTER_CUTOFF:g} Hz, {window(False)} [N.m]", "{:.2e}"),
    ("chattering_tv_step", f"chattering: TV of tau > {CHATTER_CUTOFF:g} Hz, {window(False)} [N.m/s]", "{:.3g}"),
    ("torque_tv", f"TV of all of tau, {window()} [N.m/s]", "{:.3g}"),
]
