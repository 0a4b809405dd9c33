"""What each law costs on the board: instructions per control step, counted by the emulator
(qemu's -icount: virtual time advances 2^ICOUNT ns per instruction, so the board counter's
ticks over a step give its instructions exactly), and the code and static memory each law
adds to a firmware image (a library built with that law alone, against one with none)."""

import pathlib
import re
import subprocess
import tempfile

import numpy as np

from smcstudy import ROOT
from smcstudy.core import models
from smcstudy.firmware import board, record

# The laws' features in laws-c/Cargo.toml.
FEATURE = {"SMC": "smc", "SaturationSMC": "saturation-smc", "PDParallelSMC": "pd-parallel-smc",
           "FuzzySMC": "fuzzy-smc", "SuperTwistingSMC": "super-twisting-smc"}
TICKS_PER_INSTRUCTION = 2 ** board.ICOUNT * 1e-9 * board.CLOCK_HZ  # 25.6
# The clock the share of the sample period is given at: a common Cortex-M4F part's top speed.
MHZ = 168
PERIOD = 1e-3


def instructions(controller, scenario, steps=record.STEPS):
    """Instructions of each smc_step over the FMU loop's inputs (the call included), and the
    stack bytes each used."""
    rec = record.loop(controller, scenario, steps)
    with tempfile.TemporaryDirectory() as d:
        _, raw = board.run("m4", record.replay_bytes(controller, rec), d, ticks=True)
    words = np.frombuffer(raw, dtype="<u4")
    empty, per_step = float(words[0]), words[1:].reshape(-1, 2)
    count = (per_step[:, 0] - empty) / TICKS_PER_INSTRUCTION
    whole = np.round(count)
    if np.abs(count - whole).max() > 0.1:
        raise RuntimeError(f"{controller}: the tick counts are not whole instructions")
    return whole.astype(int), per_step[:, 1].astype(int)


def sizes(elf):
    """(code, static memory) of an image in bytes: text (with rodata), data + bss."""
    out = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(x) for x in out.splitlines()[1].split()[:3])
    return text, data + bss


def law_images():
    """An image per law built with that law alone, and one with none: their sizes."""
    target = ROOT / "target" / "firmware-laws"
    out = {}
    for name, features in [("none", [])] + [(c, [FEATURE[c]]) for c in models.CONTROLLERS]:
        board.build(features=features, target_dir=target)
        lib = target / board.TARGET / "firmware" / "libsmc_laws_c.a"
        dest = target / "images" / name
        subprocess.run(["make", "--quiet", "-C", str(ROOT / "firmware"), f"M4_LIB={lib}", f"OUT={dest}",
                        f"{dest}/replay-m4.elf"], check=True)
        out[name] = sizes(dest / "replay-m4.elf")
    return out


def rows(per_step, images):
    """One row per law: instructions per step (mean, max), the lower bound on the share of
    the sample period, code and static memory the law adds."""
    base = images["none"]
    out = []
    for c in models.CONTROLLERS:
        n = np.concatenate([per_step[c, s] for s in record.SCENARIOS])
        share = n.max() / (MHZ * 1e6 * PERIOD)
        code, static = (a - b for a, b in zip(images[c], base))
        out.append((c, int(round(n.mean())), int(n.max()), share, code, static))
    return out


def table(per_step, images):
    lines = [f"| law | instructions per step, mean | max | at least this share of {PERIOD * 1e3:g} ms at {MHZ} MHz | code added [bytes] | static memory added [bytes] |",
             "|---|---|---|---|---|---|"]
    for c, mean, top, share, code, static in rows(per_step, images):
        lines.append(f"| {c} | {mean} | {top} | {share:.1%} | {code} | {static} |")
    return lines
