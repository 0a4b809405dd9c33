"""`smcstudy firmware`: builds the firmware C library and the replay program for the host and
the emulated boards (Cortex-M4F and M7), replays every law's FMU loops into all three, runs
every law in the loop on the M4F board, measures the cost, and writes the tables of
docs/firmware.md (the firmware block).

    python -m smcstudy firmware [--print] [--no-sizes]
"""

import tempfile

from smcstudy.core import models
from smcstudy.firmware import board, cost, pil, record, replayfile


def check_tools():
    missing = board.missing_tools()
    if missing:
        raise SystemExit(f"smcstudy firmware: error: {', '.join(missing)} not found (scripts/toolchains.sh installs them)")


def replay_all():
    """Per law and scenario: the FMU loop's recording replayed on the host and on both boards
    (with the cost counter), and the loop closed through the M4F board."""
    out = {}
    for c in models.CONTROLLERS:
        for s in record.SCENARIOS:
            rec = record.loop(c, s)
            data = record.replay_bytes(c, rec)
            with tempfile.TemporaryDirectory() as d:
                host = replayfile.outputs(board.run("host", data, d))
                raw, ticks = board.run("m4", data, d, ticks=True)
                raw7, ticks7 = board.run("m7", data, d, ticks=True)
            m4, m7 = replayfile.outputs(raw), replayfile.outputs(raw7)
            (n4, stack), n7 = cost.decode(ticks), cost.decode(ticks7)[0]
            loop = pil.closed_loop(c, s)
            out[c, s] = {
                "steps": len(rec["t"]),
                "host": record.equal_bits(host[0], rec["tau"]),
                "board": record.equal_bits(m4[0], rec["tau"]),
                "board_S": record.equal_bits(m4[1], rec["S"]),
                "m7": record.equal_bits(m7[0], rec["tau"]),
                "pil": min(record.equal_bits(loop[k], rec[k]) for k in ("q", "dq", "tau")),
                "instructions": n4,
                "stack": stack,
                "instructions_m7": n7,
            }
    return out


def equality_table(res):
    lines = ["| law | scenario | steps | torque equal, host build | torque equal, M4F board | S equal, M4F board "
             "| torque equal, M7 board (double FPU) | loop through the M4F board equal (q, dq, torque) |",
             "|---|---|---|---|---|---|---|---|"]
    for (c, s), r in res.items():
        lines.append(f"| {c} | {s} | {r['steps']} | {r['host']} | {r['board']} | {r['board_S']} | {r['m7']} | {r['pil']} |")
    return lines


def block(res, images):
    per_step = {k: r["instructions"] for k, r in res.items()}
    per_step_m7 = {k: r["instructions_m7"] for k, r in res.items()}
    stack = {c: max(int(res[c, s]["stack"].max()) for s in record.SCENARIOS) for c in models.CONTROLLERS}
    lines = ["Bit for bit: the number of steps, of each loop, where every bit agrees with the controller FMU's. "
             f"The boards are qemu's {board.BOARDS['m4'][1]} (Cortex-M4F: doubles in software) and "
             f"{board.BOARDS['m7'][1]} (Cortex-M7, the library built for its double-precision FPU).", ""]
    lines += equality_table(res)
    lines += ["", "Cost on the boards: instructions counted by the emulator over each smc_step of both loops, on the "
              "Cortex-M4F (doubles in software: its FPU is single-precision) and on the Cortex-M7 with its double FPU; "
              "on the Cortex-M4F also the code and static memory "
              "the library takes in the replay image when built with that law alone (from the linker's map: the law, "
              "surfaces and tau_eq, libm and the software double arithmetic); the stack one step used at most. "
              f"The controller's storage is the caller's: {cost.storage()} bytes for any law.", ""]
    lines += cost.table(per_step, per_step_m7, images, stack)
    return "\n".join(lines)


def main(argv):
    from smcstudy.core.cli import Parser
    from smcstudy.reports import readme
    ap = Parser(prog="python -m smcstudy firmware", description=__doc__.split("\n\n")[0])
    ap.add_argument("--print", action="store_true", help="print the block instead of rewriting docs/firmware.md")
    ap.add_argument("--no-sizes", action="store_true", help="leave out the per-law images (their sizes read 0)")
    args = ap.parse_args(argv)
    check_tools()
    board.build()
    res = replay_all()
    images = cost.law_images() if not args.no_sizes else None
    readme.emit("firmware", block(res, images), args.print)
    return 0
