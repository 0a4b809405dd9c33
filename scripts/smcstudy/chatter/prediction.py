"""The describing-function prediction of each law's chattering against the closed loop with
a second-order actuator (docs/chattering.md): per law, actuator time constant and axis, the
predicted and the measured frequency and first-harmonic amplitude of S and of the applied
torque; for SaturationSMC also the largest boundary layer with a cycle, against a scan in
phi. Writes results/prediction.md and returns its lines.

    python -m smcstudy prediction [--quick]"""

import math

import numpy as np

from smcstudy.chatter import describing, harmonic, pool
from smcstudy.core import cosim
from smcstudy.core.cli import Parser
from smcstudy.core.metrics import resolved
from smcstudy.reports import stamp

H = cosim.STEP
# Actuator time constants as multiples of the step, and one run with a delay of one step.
CASES = [(2, 0), (5, 0), (10, 0), (20, 0), (5, 1)]
STOP, FROM = 5.0, 2.0  # run length and the start of the measured window [s]
FREQ_TOL, AMP_TOL = 0.10, 0.20
LAWS = {"SMC": {}, "SaturationSMC": {"phi[1]": 0.02, "phi[2]": 0.02, "phi[3]": 0.02}, "SuperTwistingSMC": {}}
PHI_SCAN = (0.5, 0.7, 0.85, 1.0, 1.2, 1.5, 2.0)  # times the predicted largest phi
SCAN_CASES = [(5, 0), (20, 0)]


def inverse_inertia():
    """H^-1 at the target attitude of the nominal plant."""
    ia, ic = cosim.start_values("SphericalMotor")["Ia"], cosim.start_values("SphericalMotor")["Ic"]
    b = cosim.start_values("SMC")["step_target[2]"]
    s, c = math.sin(b), math.cos(b)
    return np.linalg.inv(np.array([[ia * s * s + ic * c * c, 0.0, ic * c], [0.0, ia, 0.0], [ic * c, 0.0, ic]]))


def axis_inertias(mode="locked"):
    """The inertia each axis sees: "locked", 1 / sum_j |(H^-1)_ij| (the axes' cycles in phase);
    "onset", 1 / (the largest eigenvalue of its block of coupled axes); "alone", 1 / (H^-1)_ii."""
    M = inverse_inertia()
    if mode == "alone":
        return 1.0 / np.diag(M)
    if mode == "locked":
        return 1.0 / np.abs(M).sum(axis=1)
    coupled = np.abs(M) > 1e-12 * np.abs(M).max()
    out = np.empty(3)
    for i in range(3):
        block = np.nonzero(coupled[i])[0]
        out[i] = 1.0 / np.linalg.eigvalsh(M[np.ix_(block, block)]).max()
    return out


def loops(mu_steps, delay_steps, mode="locked"):
    lam = cosim.start_values("SMC")["lambda[1]"]
    return [describing.Loop(J=J, lam=lam, h=H, order=2, mu=mu_steps * H, delay=delay_steps * H, holds=2)
            for J in axis_inertias(mode)]


def predicted(law, loop, params):
    v = {**cosim.start_values(law), **params}
    if law == "SMC":
        return describing.relay(loop, v["K[1]"])
    if law == "SaturationSMC":
        return describing.saturation(loop, v["K[1]"], v["phi[1]"])
    return describing.super_twisting(loop, v["k1[1]"], v["k2[1]"])


def measured(law, params, mu_steps, delay_steps, stop=STOP):
    actuator = {"order": 2, "mu": mu_steps * H, "delay": delay_steps * H}
    r = cosim.closed_loop(law, cosim.SCENARIOS["nominal"], params, stop=stop,
                          parasitics={"Actuator": actuator, "Sensor": cosim.IDEAL_PARASITICS["Sensor"]})
    keep = r["time"] >= FROM - 1e-12
    t = r["time"][keep]
    out = []
    for i in range(3):
        f, a = harmonic.dominant(t, r["S"][keep, i])
        _, at = harmonic.dominant(t, r["tau_in"][keep, i])
        out.append((f, a, at))
    return out


def rows(quick=False):
    cases = CASES[:1] if quick else CASES
    tasks = [(law, params, mu_steps, delay_steps) for law, params in LAWS.items() for mu_steps, delay_steps in cases]
    out = []
    for (law, params, mu_steps, delay_steps), meas in zip(tasks, pool.starmap(measured, tasks)):
        for axis, (loop, (f, a, at)) in enumerate(zip(loops(mu_steps, delay_steps), meas), 1):
            p = predicted(law, loop, params)
            out.append({"law": law, "mu": mu_steps * H, "delay": delay_steps * H, "axis": axis,
                        "f_pred": p.frequency if p else math.nan, "f_meas": f,
                        "a_pred": p.amplitude_S if p else math.nan, "a_meas": a,
                        "tau_pred": p.amplitude_torque if p else math.nan, "tau_meas": at})
    return out


def phi_scan(quick=False):
    """Per case and axis: the predicted largest phi, and the measured one bracketed by the scan
    (all axes share phi; an axis has a cycle when its S amplitude exceeds phi / 10)."""
    K = cosim.start_values("SaturationSMC")["K[1]"]
    cases = SCAN_CASES[:1] if quick else SCAN_CASES
    pred = {c: [describing.largest_phi(loop, K) for loop in loops(*c, "onset")] for c in cases}
    tasks = [(c, resolved(min(pred[c]) * m)) for c in cases for m in PHI_SCAN]
    meas = pool.starmap(measured, [("SaturationSMC", {f"phi[{i}]": phi for i in (1, 2, 3)}, *c) for c, phi in tasks])
    out = []
    for c in cases:
        cycles = {phi: [a > phi / 10 for _, a, _ in m] for (cc, phi), m in zip(tasks, meas) if cc == c}
        for axis in range(3):
            with_cycle = [phi for phi, cyc in cycles.items() if cyc[axis]]
            without = [phi for phi, cyc in cycles.items() if not cyc[axis]]
            out.append({"mu": c[0] * H, "delay": c[1] * H, "axis": axis + 1, "phi_pred": pred[c][axis],
                        "largest_with": max(with_cycle) if with_cycle else math.nan,
                        "smallest_without": min(without) if without else math.nan,
                        "consistent": bracketed(pred[c][axis], with_cycle, without)})
    return out


def bracketed(pred, with_cycle, without):
    """The prediction lies between the largest phi with a cycle and the smallest without,
    within the frequency tolerance (the scan's points are 15 % to 25 % apart)."""
    lo = max(with_cycle) if with_cycle else 0.0
    hi = min(without) if without else math.inf
    return lo <= hi and lo * (1 - FREQ_TOL) <= pred <= hi * (1 + FREQ_TOL)


def within(meas, pred, tol):
    return math.isfinite(pred) and abs(meas / pred - 1.0) <= tol


def g(x, digits=3):
    return "-" if not math.isfinite(x) else f"{x:.{digits}g}"


def report(table, scan):
    lines = ["Describing-function prediction against the closed loop: the nominal plant's step, "
             f"controller defaults, a second-order actuator 1/(mu s + 1)^2 (and a delay where given), "
             f"an ideal sensor, h = {H * 1e3:g} ms; measured over [{FROM:g}, {STOP:g}] s as the dominant "
             "frequency of S and the first-harmonic amplitudes of S and of the applied torque there "
             "(docs/chattering.md). Tolerances: frequency "
             f"{FREQ_TOL:.0%}, amplitude {AMP_TOL:.0%}.", "",
             "| law | mu [ms] | delay [ms] | axis | f predicted [Hz] | f measured [Hz] | S amplitude predicted | "
             "measured | torque amplitude predicted [N.m] | measured | within |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        ok = within(r["f_meas"], r["f_pred"], FREQ_TOL) and within(r["a_meas"], r["a_pred"], AMP_TOL)
        lines.append(f"| {r['law']} | {r['mu'] * 1e3:g} | {r['delay'] * 1e3:g} | {r['axis']} | {g(r['f_pred'])} | "
                     f"{g(r['f_meas'])} | {g(r['a_pred'])} | {g(r['a_meas'])} | {g(r['tau_pred'])} | "
                     f"{g(r['tau_meas'])} | {'yes' if ok else '**no**'} |")
    n_ok = sum(within(r["f_meas"], r["f_pred"], FREQ_TOL) and within(r["a_meas"], r["a_pred"], AMP_TOL) for r in table)
    lines += ["", f"Within both tolerances: {n_ok} of {len(table)} rows.", "",
              "SaturationSMC: the largest boundary layer phi at which the describing function predicts a "
              "limit cycle (K |W(j w_pi)|), against a scan of phi at " +
              ", ".join(f"{m:g}" for m in PHI_SCAN) + " times the smallest axis's prediction (a cycle: "
              "S's first-harmonic amplitude above phi / 10).", "",
              "| mu [ms] | axis | largest phi predicted [rad/s] | largest phi with a cycle | smallest without | "
              f"prediction in the bracket (+-{FREQ_TOL:.0%}) |", "|---|---|---|---|---|---|"]
    for r in scan:
        lines.append(f"| {r['mu'] * 1e3:g} | {r['axis']} | {g(r['phi_pred'])} | {g(r['largest_with'])} | "
                     f"{g(r['smallest_without'])} | {'yes' if r['consistent'] else '**no**'} |")
    return lines


def parse(argv):
    p = Parser(prog="python -m smcstudy prediction", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="one actuator case only, printed, nothing written")
    return p.parse_args(argv)


def write(say=print):
    """The full table into results/prediction.md (the main job's step); returns its lines."""
    lines = report(rows(), phi_scan())
    (cosim.ROOT / "results" / "prediction.md").write_text(stamp.stamped("\n".join(lines) + "\n"))
    say(next(line for line in lines if line.startswith("Within")))
    return lines


def main(argv):
    args = parse(argv)
    if args.quick:
        print("\n".join(report(rows(True), phi_scan(True))))
        return 0
    print("\n".join(write(lambda s: None)))
    return 0
