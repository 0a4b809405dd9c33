"""Regenerates fmu-tests/reference/ from the independent numpy/scipy reference.

    python fmu-tests/make_reference.py [SCENARIO or CONTROLLER ...]    # only the loops named
"""

import pathlib

import numpy as np

import plant_reference as ref
from smcstudy.core import cosim

HERE = pathlib.Path(__file__).parent

# The scripted-torque run: 1 s, 1 ms communication steps, disturbance on.
PLANT_RUN = dict(stop=1.0, step=0.001, std=0.3, hold=0.01, seed=2016, dq0=(0.3, -0.2, 0.5))


def plant_scripted():
    n = round(PLANT_RUN["stop"] / PLANT_RUN["step"])
    times = np.arange(n + 1) * PLANT_RUN["step"]
    x = ref.simulate(times, ref.scripted_torque, dq0=PLANT_RUN["dq0"], std=PLANT_RUN["std"],
                     hold=PLANT_RUN["hold"], seed=PLANT_RUN["seed"])
    keep = slice(0, n + 1, 10)  # every 10 ms
    table = np.column_stack([times[keep], x[keep]])
    header = "time,q[1],q[2],q[3],dq[1],dq[2],dq[3]"
    np.savetxt(HERE / "reference" / "plant_scripted.csv", table, delimiter=",", header=header,
               comments="", fmt="%.17g")




# The closed loops of docs/spec.md section 5, from the independent loop reference: every
# scenario (its plant parameters are data of the spec, kept in one place).
LOOP_SCENARIOS = cosim.SCENARIOS
LOOP_CONTROLLERS = cosim.CONTROLLERS
LOOP_EVERY = 10  # keep every 10th communication point (10 ms)


def loop_file(controller, scenario):
    return HERE / "reference" / f"loop_{controller}_{scenario}.csv"


def loops(names=None):
    """The loop references; `names`: only the scenarios and controllers named (all of a kind
    when none of it is named)."""
    import loop_reference

    names = set(names or ())
    only = lambda kind, x: x in names or not names & set(kind)
    for c in LOOP_CONTROLLERS:
        for s, pp in LOOP_SCENARIOS.items():
            if not (only(LOOP_CONTROLLERS, c) and only(LOOP_SCENARIOS, s)):
                continue
            t, q, tau = loop_reference.run(c, pp)
            table = np.column_stack([t, q, tau])[::LOOP_EVERY]
            header = "time,q[1],q[2],q[3],tau[1],tau[2],tau[3]"
            np.savetxt(loop_file(c, s), table, delimiter=",", header=header, comments="", fmt="%.17g")
            print(f"wrote {loop_file(c, s).name}")


if __name__ == "__main__":
    import sys
    if len(sys.argv) == 1:
        plant_scripted()
    loops(sys.argv[1:])
