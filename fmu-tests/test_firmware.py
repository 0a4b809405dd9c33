"""The laws as firmware (docs/firmware.md).

Each controller FMU's loops are recorded and replayed into the C library, built for the host
and for an emulated Cortex-M4F board. (The main job also replays them on the Cortex-M7 build:
`smcstudy firmware`; the tests leave that build out for time.)
Every build must give the FMU's torque bit for bit, and the loop closed through the board
must be the FMU loop. The board image links no panic code, the cost block is what the board
counts, and bad replay files are refused."""

import re
import struct
import subprocess

import numpy as np
import pytest

from smcstudy.core import models
from smcstudy.firmware import board, cost, pil, record, replayfile
from smcstudy.reports import readme

# The board's per-step counts of the replays below, for the cost block's test.
COUNTS = {}


@pytest.fixture(scope="module")
def built():
    missing = board.missing_tools()
    if missing:
        pytest.fail(f"{', '.join(missing)} not found: scripts/toolchains.sh installs them")
    board.build(boards=("m4",))


@pytest.mark.parametrize("scenario", record.SCENARIOS)
@pytest.mark.parametrize("law", models.CONTROLLERS)
def test_every_torque_on_the_board_and_on_the_host_is_the_fmus_bit_for_bit(built, law, scenario, tmp_path):
    rec = record.loop(law, scenario)
    steps = len(rec["t"])
    assert steps == 8000
    data = record.replay_bytes(law, rec)
    tau, s = replayfile.outputs(board.run("host", data, tmp_path))
    assert (record.equal_bits(tau, rec["tau"]), record.equal_bits(s, rec["S"])) == (steps, steps)
    raw, ticks = board.run("m4", data, tmp_path, ticks=True)
    tau, s = replayfile.outputs(raw)
    assert (record.equal_bits(tau, rec["tau"]), record.equal_bits(s, rec["S"])) == (steps, steps)
    COUNTS[law, scenario] = cost.decode(ticks)


def test_one_changed_input_bit_shows_in_the_torque(built, tmp_path):
    """The comparison can fail: the last bit of one measured angle flipped at step 100."""
    rec = record.loop("SMC", "nominal")
    q = rec["q"].copy()
    q[100, 1] = np.frombuffer((q[100, 1:2].view("<u8") ^ 1).tobytes(), dtype="<f8")[0]
    data = record.replay_bytes("SMC", {**rec, "q": q})
    for where in ("host", "m4"):
        tau, _ = replayfile.outputs(board.run(where, data, tmp_path))
        same = np.all(tau.view("<u8") == rec["tau"].view("<u8"), axis=1)
        assert same[:100].all() and not same[100], where


def test_the_loop_closed_through_the_board_is_the_fmu_loop(built):
    rec = record.loop("FuzzySMC", "uncertain_smooth")
    loop = pil.closed_loop("FuzzySMC", "uncertain_smooth")
    assert [record.equal_bits(loop[k], rec[k]) for k in ("q", "dq", "tau")] == [8000] * 3


@pytest.mark.parametrize("where", ["m4"])
def test_the_board_image_links_no_panic_code(built, where):
    elf = board.BOARDS[where][0]
    symbols = subprocess.run(["arm-none-eabi-nm", "-C", str(elf)], capture_output=True, text=True, check=True).stdout
    assert "smc_step" in symbols and "smc_laws::fuzzy::Mamdani::infer" in symbols
    assert not [s for s in symbols.splitlines() if re.search(r"panic|rust_begin_unwind", s)]


def _bad(tmp_path, where, data):
    (tmp_path / "in.bin").write_bytes(data)
    if where == "host":
        cmd = [str(board.HOST), "in.bin", "out.bin"]
    else:
        elf, machine = board.BOARDS[where]
        cmd = board.qemu(elf, ["in.bin", "out.bin"], machine=machine)
    return subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("where", ["host", "m4"])
def test_a_bad_replay_file_is_refused_with_its_reason(built, where, tmp_path):
    params = replayfile.parameters("SaturationSMC")
    good = replayfile.header("SaturationSMC", params, 1) + replayfile.record(0.0, 1e-3, [0.5, 0.7, 0.1], [0] * 3)
    assert _bad(tmp_path, where, good).returncode == 0
    cases = {
        b"XXXX" + good[4:]: "not a replay file",
        replayfile.header("SaturationSMC", params + [("nonsense", 1.0)], 1): "nonsense: the law has no parameter",
        replayfile.header("SaturationSMC", params + [("phi[2]", -1.0)], 1): "phi[2]: a parameter is outside its range",
        replayfile.header("SaturationSMC", params, 2) + good[-64:]: "short input",
        good[:-64] + struct.pack("<8d", 0, 1e-3, float("nan"), 0, 0, 0, 0, 0): "step: an input, t or h is not finite",
    }
    for data, reason in cases.items():
        p = _bad(tmp_path, where, data)
        assert p.returncode != 0 and reason in p.stderr, (reason, p.returncode, p.stderr)


def _committed_costs():
    text = readme.block("firmware") or ""
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 9 and cells[0] in models.CONTROLLERS and cells[1].isdigit():
            rows[cells[0]] = (int(cells[1]), int(cells[2]), int(cells[6]))
    return rows


def test_the_cost_block_is_what_the_board_counts(built):
    committed = _committed_costs()
    assert sorted(committed) == sorted(models.CONTROLLERS)
    for law in models.CONTROLLERS:
        runs = [COUNTS.get((law, s)) or cost.instructions(law, s) for s in record.SCENARIOS]
        n = np.concatenate([r[0] for r in runs])
        stack = max(int(r[1].max()) for r in runs)
        assert committed[law] == (int(round(n.mean())), int(n.max()), stack), law
