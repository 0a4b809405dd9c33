"""The prediction of each law's chattering against the closed loop with a second-order
actuator (docs/chattering.md): per law at its default gains, actuator time constant and
axis, the describing function's cycle and the exact sampled-relay cycles (tsypkin.py, every
coexisting one listed) against the measured frequency and first-harmonic amplitudes of S and
of the applied torque (harmonic.steady: the same in every sub-window, or flagged as not one
tone); for SaturationSMC also the largest boundary layer with a cycle, against a scan in
phi. Tolerances are symmetric (|log(measured / predicted)|). Writes results/prediction.md
and returns its lines.

    python -m smcstudy prediction [--quick]"""

import math

import numpy as np

from smcstudy.chatter import describing, harmonic, pool, tsypkin
from smcstudy.core import cosim
from smcstudy.core.cli import Parser
from smcstudy.core.metrics import resolved
from smcstudy.reports import stamp

H = cosim.STEP
# Actuator time constants as multiples of the step, and one run with a delay of one step.
CASES = [(2, 0), (5, 0), (10, 0), (20, 0), (5, 1)]
STOP, FROM = 5.0, 2.0  # run length and the start of the measured window [s]
FREQ_TOL, AMP_TOL = 0.10, 0.20
LAWS = {"SMC": {}, "SaturationSMC": {}, "SuperTwistingSMC": {}}  # every law at its default gains
NO_CYCLE = 0.1  # a boundary-layer loop has no cycle where S's amplitude is below this times phi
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


def measured(law, params, mu_steps, delay_steps, stop=STOP, substeps=1):
    """Per axis (frequency, S amplitude, torque amplitude, one tone) over [FROM, stop];
    substeps: the drive's exchanges per controller step (cosim.closed_loop)."""
    actuator = {"order": 2, "mu": mu_steps * H, "delay": delay_steps * H}
    r = cosim.closed_loop(law, cosim.SCENARIOS["nominal"], params, stop=stop, drive_substeps=substeps,
                          parasitics={"Actuator": actuator, "Sensor": cosim.IDEAL_PARASITICS["Sensor"]})
    keep = r["time"] >= FROM - 1e-12
    t = r["time"][keep]
    out = []
    for i in range(3):
        f, a, one = harmonic.steady(t, r["S"][keep, i])
        _, at, _ = harmonic.steady(t, r["tau_in"][keep, i])
        out.append((f, a, at, one))
    return out


def exact(law, loop, params):
    """The exact sampled-relay cycles of SMC's loop ([]: none); None for the other laws, which
    are not a relay: a boundary layer's cycle crosses its linear zone each half period, and
    super-twisting switches an integral."""
    if law != "SMC":
        return None
    v = {**cosim.start_values(law), **params}
    return tsypkin.cycles(loop.J, loop.lam, loop.h, v["K[1]"], loop.mu, loop.order, round(loop.delay / loop.h))


def cycle_measured(law, params, a):
    """Whether the run has a cycle: always for the relay and super-twisting, for a boundary
    layer where S's amplitude reaches NO_CYCLE x phi."""
    if law != "SaturationSMC":
        return True
    return a >= NO_CYCLE * {**cosim.start_values(law), **params}["phi[1]"]


def rows(quick=False):
    cases = CASES[:1] if quick else CASES
    tasks = [(law, params, mu_steps, delay_steps) for law, params in LAWS.items() for mu_steps, delay_steps in cases]
    out = []
    for (law, params, mu_steps, delay_steps), meas in zip(tasks, pool.starmap(measured, tasks)):
        for axis, (loop, (f, a, at, one)) in enumerate(zip(loops(mu_steps, delay_steps), meas), 1):
            p = predicted(law, loop, params)
            cyc = exact(law, loop, params)
            near = tsypkin.nearest(cyc or [], f)
            out.append({"law": law, "mu": mu_steps * H, "delay": delay_steps * H, "axis": axis,
                        "f_pred": p.frequency if p else math.nan, "f_meas": f,
                        "a_pred": p.amplitude_S if p else math.nan, "a_meas": a,
                        "tau_pred": p.amplitude_torque if p else math.nan, "tau_meas": at,
                        "one_tone": one, "cycle": cycle_measured(law, params, a), "exact": cyc, "near": near})
    return out


# The drive's second hold: SMC at mu = 2 ms with plant, Actuator and Sensor exchanged N times
# per controller step (the controller still at h), N doubling.
HOLD_CASE, HOLD_SUBSTEPS, CONVERGED = (2, 0), (1, 2, 4, 8, 16), 0.01


def hold_gaps(quick=False):
    steps = [n for n in (HOLD_SUBSTEPS[:2] if quick else HOLD_SUBSTEPS) if n > 1]
    return dict(zip(steps, pool.starmap(ideal_gap, [(n,) for n in steps])))


def hold_rows(quick=False):
    """Per N and axis: the measured cycle and the exact cycles with N exchanges per step."""
    steps = HOLD_SUBSTEPS[:2] if quick else HOLD_SUBSTEPS
    meas = pool.starmap(measured, [("SMC", {}, *HOLD_CASE, STOP, n) for n in steps])
    K = cosim.start_values("SMC")["K[1]"]
    out = []
    for n, m in zip(steps, meas):
        for axis, (loop, (f, a, _, one)) in enumerate(zip(loops(*HOLD_CASE), m), 1):
            cyc = [c for c in tsypkin.cycles(loop.J, loop.lam, H, K, loop.mu, loop.order, 0, substeps=n)
                   if c.amplitude_S >= 1e-3]
            out.append({"substeps": n, "axis": axis, "f": f, "a": a, "one_tone": one, "exact": cyc})
    return out


def ideal_gap(substeps, stop=STOP):
    """max |q| difference between the loop with an ideal Actuator and Sensor exchanged
    `substeps` times per step and exchanged once: the plant's integration over h / N steps."""
    drive = {"Actuator": cosim.IDEAL_PARASITICS["Actuator"], "Sensor": cosim.IDEAL_PARASITICS["Sensor"]}
    runs = [cosim.closed_loop("SMC", cosim.SCENARIOS["nominal"], stop=stop, parasitics=drive, drive_substeps=n)
            for n in (1, substeps)]
    return float(abs(runs[1]["q"] - runs[0]["q"]).max())


def settled(rows):
    """The smallest N whose exact cycles (every one, every axis) move by under CONVERGED in
    frequency and amplitude when N doubles, or None."""
    by = {}
    for r in rows:
        by.setdefault(r["substeps"], []).append(r["exact"])
    ns = sorted(by)
    for a, b in zip(ns, ns[1:]):
        if b == 2 * a and all(len(x) == len(y) and all(abs(p.frequency / q.frequency - 1) < CONVERGED and
                                                       abs(p.amplitude_S / q.amplitude_S - 1) < CONVERGED
                                                       for p, q in zip(x, y)) for x, y in zip(by[a], by[b])):
            return a
    return None


def hold_lines(rows, gaps):
    """gaps: {N: ideal_gap(N)}."""
    n = settled(rows)
    out = ["The drive's second hold: the co-simulated loop exchanges Actuator, plant and Sensor once per "
           "controller step, so the plant holds the Actuator's output over the step, which no physical drive "
           "does. Here SMC at mu = 2 ms (the first case above) with plant, Actuator and Sensor exchanged N "
           "times per step at h / N, the controller still sampling at h (`cosim.closed_loop(..., drive_substeps=N)`), "
           "against the exact cycles of the same loop (every coexisting one: frequency / S amplitude).", "",
           "| N | axis | f measured [Hz] | S amplitude measured | one tone | exact cycles [Hz / S amplitude] |",
           "|---|---|---|---|---|---|"]
    for r in rows:
        ex = ", ".join(f"{c.frequency:.3g} / {c.amplitude_S:.3g}" for c in r["exact"]) or "none"
        out.append(f"| {r['substeps']} | {r['axis']} | {g(r['f'])} | {g(r['a'])} | {'yes' if r['one_tone'] else 'no'} "
                   f"| {ex} |")
    one = [r for r in rows if r["one_tone"]]
    on = sum(on_cycle(r) for r in one)
    out += ["", (f"The exact cycles settle at N = {n}: doubling it moves none of them by {CONVERGED:.0%} in frequency "
                 "or amplitude." if n else "The exact cycles do not settle within the N run.")
            + f" {on} of the {len(one)} one-tone measured rows sit on one of their N's exact cycles (frequency within "
            f"{harmonic.TONE_F:.0%}, amplitude within {harmonic.TONE_A:.0%}); a run may sit on another of the "
            "coexisting cycles at another N. With an ideal Actuator and Sensor the loop exchanged N times stays the "
            "ideal loop up to the plant's own integration over h / N: max |q| difference from N = 1 "
            + ", ".join(f"{v:.1e} rad at N = {k}" for k, v in gaps.items())
            + f" over {STOP:g} s. The gain sweeps' drive loops still exchange once per step (docs/chattering.md)."]
    return out


def on_cycle(r):
    return any(abs(r["f"] / c.frequency - 1) <= harmonic.TONE_F and abs(r["a"] / c.amplitude_S - 1) <= harmonic.TONE_A
               for c in r["exact"])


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
        cycles = {phi: [a > phi / 10 for _, a, _, _ in m] for (cc, phi), m in zip(tasks, meas) if cc == c}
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
    """|log(meas / pred)| <= log(1 + tol): the same tolerance whichever is larger."""
    return math.isfinite(pred) and pred > 0 and meas > 0 and abs(math.log(meas / pred)) <= math.log1p(tol)


def g(x, digits=3):
    return "-" if not math.isfinite(x) else f"{x:.{digits}g}"


def agrees(r, f, a):
    """A prediction (f, a; nan: no cycle) against the row's measurement: both tolerances where
    a cycle is predicted and measured, or neither has one."""
    if not math.isfinite(f):
        return not r["cycle"]
    return r["cycle"] and within(r["f_meas"], f, FREQ_TOL) and within(r["a_meas"], a, AMP_TOL)


def verdicts(r):
    """(describing function, exact) agreement of a row: 'yes', 'no', '-' (no exact method),
    or 'not one tone' where the measured cycle is not one tone."""
    if r["cycle"] and not r["one_tone"]:
        return "not one tone", "not one tone"
    df = "yes" if agrees(r, r["f_pred"], r["a_pred"]) else "**no**"
    if r["exact"] is None:
        return df, "-"
    near = r["near"]
    ex = agrees(r, near.frequency if near else math.nan, near.amplitude_S if near else math.nan)
    return df, "yes" if ex else "**no**"


def exact_cell(r):
    if r["exact"] is None:
        return "-"
    return ", ".join(f"{c.frequency:.3g}" for c in r["exact"] if c.amplitude_S >= 1e-3) or "none"


def near_cell(r, key):
    return "-" if r["near"] is None else g(getattr(r["near"], key))


def score_lines(table):
    one = [r for r in table if not (r["cycle"] and not r["one_tone"])]
    df = sum(verdicts(r)[0] == "yes" for r in one)
    with_exact = [r for r in one if r["exact"] is not None]
    ex = sum(verdicts(r)[1] == "yes" for r in with_exact)
    return [f"Within both tolerances: the describing function {df} of {len(one)} one-tone rows, the exact "
            f"sampled-relay cycles {ex} of {len(with_exact)} (SMC's, the relay); "
            f"{len(table) - len(one)} of {len(table)} rows are not one tone (their sub-windows disagree by more "
            f"than {harmonic.TONE_F:.0%} in frequency or {harmonic.TONE_A:.0%} in amplitude) and are not scored."]


def report(table, scan):
    lines = ["Prediction against the closed loop: the nominal plant's step, every law at its default gains, a "
             f"second-order actuator 1/(mu s + 1)^2 (and a delay where given), an ideal sensor, h = {H * 1e3:g} ms. "
             "Predicted by the describing function (DF) and by the exact symmetric cycles of the sampled relay "
             "(Tsypkin's method on the co-simulated loop: every cycle that exists is listed, above 1e-3 rad/s; "
             "the one nearest the measured frequency is compared; SMC only, the one relay among the laws). "
             "Measured over "
             f"[{FROM:g}, {STOP:g}] s in three equal sub-windows: the medians of their dominant frequency of S and "
             "first-harmonic amplitudes of S and of the applied torque, and whether they agree (one tone). "
             f"Tolerances, symmetric (|log(measured / predicted)|): frequency {FREQ_TOL:.0%}, amplitude "
             f"{AMP_TOL:.0%}; a boundary layer with S's amplitude below {NO_CYCLE:g} phi has no cycle.", "",
             "| law | mu [ms] | delay [ms] | axis | f DF [Hz] | exact cycles [Hz] | f measured [Hz] | S amplitude DF | "
             "exact | measured | torque amplitude DF [N.m] | exact | measured | DF within | exact within |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        df, ex = verdicts(r)
        lines.append(f"| {r['law']} | {r['mu'] * 1e3:g} | {r['delay'] * 1e3:g} | {r['axis']} | {g(r['f_pred'])} | "
                     f"{exact_cell(r)} | {g(r['f_meas']) if r['cycle'] else 'no cycle'} | {g(r['a_pred'])} | {near_cell(r, 'amplitude_S')} | "
                     f"{g(r['a_meas'])} | {g(r['tau_pred'])} | {near_cell(r, 'amplitude_torque')} | "
                     f"{g(r['tau_meas'])} | {df} | {ex} |")
    lines += [""] + score_lines(table) + ["",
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
    lines = report(rows(), phi_scan()) + [""] + hold_lines(hold_rows(), hold_gaps())
    (cosim.ROOT / "results" / "prediction.md").write_text(stamp.stamped("\n".join(lines) + "\n"))
    say(next(line for line in lines if line.startswith("Within")))
    return lines


def main(argv):
    args = parse(argv)
    if args.quick:
        print("\n".join(report(rows(True), phi_scan(True)) + [""] + hold_lines(hold_rows(True), hold_gaps(True))))
        return 0
    print("\n".join(write(lambda s: None)))
    return 0
