"""The controller FMUs' closed loops the firmware is held to, recorded: the study's master
(core/cosim.py, Gauss-Seidel) with each law at its FMU defaults, in the scenarios where
chattering is compared. What the controller FMU was given at each communication point
(t, h, q, dq) and what it answered (tau, S)."""

import numpy as np

from smcstudy.core import cosim
from smcstudy.firmware import replayfile

SCENARIOS = cosim.CHATTER_SCENARIOS  # nominal, uncertain_smooth
STEPS = round(cosim.STOP / cosim.STEP)  # 8000


def loop(controller, scenario, steps=STEPS):
    """The FMU loop's controller inputs and outputs over `steps` steps."""
    r = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], stop=steps * cosim.STEP)
    t, h = cosim.communication_points(steps, cosim.STEP)
    k = slice(0, steps)
    return {"t": t[k], "h": h, "q": r["q"][k], "dq": r["dq"][k], "tau": r["tau"][k], "S": r["S"][k]}


def replay_bytes(controller, rec):
    """The replay file of the recording `rec` of `controller` at its defaults."""
    steps = len(rec["t"])
    head = replayfile.header(controller, replayfile.parameters(controller), steps)
    return head + replayfile.records(rec["t"], rec["h"], rec["q"], rec["dq"])


def equal_bits(a, b):
    """How many rows of a and b agree in every bit (NaN payloads included)."""
    a, b = np.ascontiguousarray(a, dtype="<f8"), np.ascontiguousarray(b, dtype="<f8")
    return int(np.all(a.view("<u8") == b.view("<u8"), axis=1).sum())
