"""Every law at its default gains with parasitic dynamics between controller and plant (the
Actuator and Sensor FMUs, docs/spec.md section 6), against the idealised loop: per case
(actuator, sensor, communication step h) and law, whether it tracks, its late error, its
chattering at the command and at the actuator's output (the torque the rotor feels), and
the applied torque's rate RMS (an actuator-wear figure). Writes results/parasitic.md.

    python -m smcstudy parasitic [--quick]"""

import math

import numpy as np

from smcstudy.chatter import pool
from smcstudy.core import cosim, metrics
from smcstudy.core.cli import Parser
from smcstudy.study import computed_torque
from smcstudy.reports import stamp

PLANT = "uncertain_smooth"  # a chattering scenario: uncertain inertias, band-limited disturbance
IDEAL = cosim.IDEAL_PARASITICS
# The drive of docs/spec.md section 6: the Actuator's and the Sensor's defaults.
DRIVE = {"Actuator": {}, "Sensor": {}}
# (name, parasitics, h [s]): the idealised loop, the drive at the four steps, and the drive
# with a slower actuator and with one step of computation delay.
CASES = [("ideal", IDEAL, 1e-3)] + [("drive", DRIVE, h) for h in (2.5e-4, 5e-4, 1e-3, 2e-3)] + [
    ("drive, mu = 10 ms", {"Actuator": {"mu": 0.01}, "Sensor": {}}, 1e-3),
    ("drive, delay = h", {"Actuator": {"delay": 1e-3}, "Sensor": {}}, 1e-3),
]
TARGET = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])


def measure(law, parasitics, h):
    if law == computed_torque.NAME:  # the yardstick, given the same actuator and sensor
        r = computed_torque.closed_loop(cosim.SCENARIOS[PLANT], TARGET, cosim.start_values("SMC")["lambda[1]"],
                                        stop=cosim.STOP, step=h, parasitics=parasitics)
    else:
        r = cosim.closed_loop(law, cosim.SCENARIOS[PLANT], stop=cosim.STOP, step=h, parasitics=parasitics)
    t, late = r["time"], r["time"] >= metrics.STEP_WINDOW - 1e-12
    applied = metrics.compute({"time": t, "q": r["q"], "tau": r["tau_in"]}, TARGET)
    command = metrics.compute({"time": t, "q": r["q"], "tau": r["tau"]}, TARGET)
    return {"tracked": metrics.tracked(t, r["q"], TARGET), "rms_error_late": applied["rms_error_late"],
            "chattering_command": command["chattering_rms"], "chattering_applied": applied["chattering_rms"],
            "rate_rms": metrics.rate_rms(r["tau_in"], h, late)}


def rows(quick=False):
    cases = CASES[:1] + CASES[3:4] if quick else CASES
    tasks = [(name, p, h, law) for name, p, h in cases for law in cosim.CONTROLLERS + [computed_torque.NAME]]
    got = pool.starmap(measure, [(law, p, h) for _, p, h, law in tasks])
    return [{"case": name, "h": h, "law": law, **m} for (name, _, h, law), m in zip(tasks, got)]


def g(x):
    return "-" if not math.isfinite(x) else f"{x:.3g}"


def report(table):
    lines = [f"Every law at its default gains on the {PLANT} plant, {cosim.STOP:g} s; the drive is the Actuator's "
             "and the Sensor's defaults (docs/spec.md section 6: order 2, mu = 2 ms; a 4096-count encoder whose "
             "rate is differenced and filtered at 2 ms). Chattering: the RMS above "
             f"{metrics.CHATTER_CUTOFF:g} Hz over {metrics.window()} of the controller's command and of the "
             "actuator's output; rate: the RMS of the applied torque's rate over the same window. "
             "Not tracked: off the target by more than "
             f"{metrics.TRACK_TOL:g} rad in the last {metrics.TRACK_WINDOW:g} s (its figures not scored).", "",
             "| case | h [ms] | law | tracks | RMS e late [rad] | chattering, command [N.m] | chattering, applied [N.m] "
             "| applied torque rate RMS [N.m/s] |", "|---|---|---|---|---|---|---|---|"]
    for r in table:
        cells = [r["rms_error_late"], r["chattering_command"], r["chattering_applied"], r["rate_rms"]]
        shown = [g(x) if r["tracked"] else "(" + g(x) + ")" for x in cells]
        lines.append(f"| {r['case']} | {r['h'] * 1e3:g} | {r['law']} | {'yes' if r['tracked'] else '**no**'} | "
                     + " | ".join(shown) + " |")
    return lines + [""] + ranking(table)


def ranking(table):
    """Per case the tracking laws ordered by applied chattering (no equal-error matching here),
    and the yardstick's own chattering in each case."""
    out = ["Order by chattering at the actuator's output, at default gains (their errors differ: this is not a "
           "comparison at equal error):", ""]
    for name, _, h in CASES:
        order = order_of(table, name, h)
        if order:
            out.append(f"- {name}, h = {h * 1e3:g} ms: " + " < ".join(order))
    return out + [""] + yardstick_lines(table) + changes(table)


def order_of(table, name, h):
    rs = [r for r in table if r["case"] == name and r["h"] == h and r["tracked"] and r["law"] != computed_torque.NAME]
    return [r["law"] for r in sorted(rs, key=lambda r: r["chattering_applied"])]


def yardstick_lines(table):
    """The yardstick (the torque the task needs, nothing else) through the same drive: what
    the applied chattering figure reads when a law adds none, per case, and the laws below it."""
    ys = [r for r in table if r["law"] == computed_torque.NAME]
    if not ys:
        return []
    out = []
    for y in ys:
        below = [r["law"] for r in table if r["case"] == y["case"] and r["h"] == y["h"] and r["tracked"]
                 and r["law"] != computed_torque.NAME and r["chattering_applied"] <= y["chattering_applied"]]
        head = (f"- {y['case']}, h = {y['h'] * 1e3:g} ms: the yardstick ({computed_torque.NAME}: the true plant and "
                "disturbance) in the same loop")
        if not y["tracked"]:
            out.append(f"{head} does not track (late RMS error {g(y['rms_error_late'])} rad): no floor for this case.")
            continue
        out.append(f"{head} tracks, applied chattering {g(y['chattering_applied'])} N.m"
                   + (f"; at or below it: {', '.join(below)}" if below else "; every tracking law above it") + ".")
    return out + [""]


def changes(table):
    """Where the drive's order differs from the idealised loop's: the least chattering law,
    and the laws that track in one loop and not in the other."""
    ideal = order_of(table, *CASES[0][::2])
    out = []
    for name, _, h in CASES[1:]:
        here = order_of(table, name, h)
        if not here or not ideal:
            continue
        what = [f"at default gains the least chattering is {here[0]}'s (ideal loop: {ideal[0]}'s)" if here[0] != ideal[0]
                else f"at default gains the least chattering is {here[0]}'s, as in the ideal loop"]
        lost = [law for law in ideal if law not in here]
        gained = [law for law in here if law not in ideal]
        verb = lambda laws: "tracks" if len(laws) == 1 else "track"
        what += [f"{', '.join(lost)} no longer {verb(lost)}"] if lost else []
        what += [f"{', '.join(gained)} {verb(gained)} here only"] if gained else []
        out.append(f"- {name}, h = {h * 1e3:g} ms against the ideal loop: " + "; ".join(what) + ".")
    return out


def ranking_lines(lines):
    """The order and change lines of a written report."""
    start = next(i for i, line in enumerate(lines) if line.startswith("Order by"))
    return lines[start:]


def write(say=print, quick=False):
    lines = report(rows(quick))
    if not quick:
        (cosim.ROOT / "results" / "parasitic.md").write_text(stamp.stamped("\n".join(lines) + "\n"))
    say("\n".join(ranking_lines(lines)))
    return lines


def main(argv):
    p = Parser(prog="python -m smcstudy parasitic", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="two cases only, printed, nothing written")
    args = p.parse_args(argv)
    print("\n".join(write(lambda s: None, args.quick)))
    return 0
