"""What each law costs on the board: instructions per control step, counted by the emulator
(qemu's -icount: virtual time advances 2^ICOUNT ns per instruction, so the board counter's
ticks over a step give its instructions exactly), and the code and static memory each law
takes in a firmware image (the library built with that law alone, from the linker's map)."""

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


def storage():
    """The bytes of a controller's storage (SMC_CONTROLLER_WORDS in laws-c/include/smc_laws.h)."""
    header = (ROOT / "laws-c" / "include" / "smc_laws.h").read_text()
    return 8 * int(re.search(r"#define SMC_CONTROLLER_WORDS (\d+)", header).group(1))


def instructions(controller, scenario, where="m4", steps=record.STEPS):
    """Instructions of each smc_step over the FMU loop's inputs (the call included), and the
    stack bytes each used."""
    rec = record.loop(controller, scenario, steps)
    with tempfile.TemporaryDirectory() as d:
        _, raw = board.run(where, record.replay_bytes(controller, rec), d, ticks=True)
    return decode(raw)


def decode(raw):
    """(instructions, stack bytes) per step from the TICKS file of a board replay."""
    words = np.frombuffer(raw, dtype="<u4")
    empty, per_step = float(words[0]), words[1:].reshape(-1, 2)
    count = (per_step[:, 0] - empty) / TICKS_PER_INSTRUCTION
    whole = np.round(count)
    if np.abs(count - whole).max() > 0.1:
        raise RuntimeError("the tick counts are not whole instructions")
    return whole.astype(int), per_step[:, 1].astype(int)


# An input section the linker placed, in its map: address, size, the file it came from.
PLACED = re.compile(r"^\s*(?:\.\S+)?\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S+)$")
DATA_START = 0x20000000  # firmware/mps2.ld: CODE below, DATA from here
# The output sections of firmware/mps2.ld that take memory on the board (not debug info).
LOADED = {".isr_vector", ".text", ".rodata", ".ARM.extab", ".ARM.exidx", ".preinit_array", ".init_array",
          ".fini_array", ".data", ".bss"}


def library_sizes(map_path):
    """(code, static memory) in bytes that the library's objects take in a linked image,
    from the linker's map: every input section of libsmc_laws_c.a it kept, by where it went."""
    text = pathlib.Path(map_path).read_text()
    placed = text[text.index("Linker script and memory map"):]
    code = static = 0
    section = None
    for line in placed.splitlines():
        if line.startswith("."):
            section = line.split()[0]  # an output section of the image
        m = PLACED.match(line)
        if m and "libsmc_laws_c.a(" in m.group(3) and section in LOADED:
            address, size = int(m.group(1), 16), int(m.group(2), 16)
            if address >= DATA_START:
                static += size
            else:
                code += size
    return code, static


def law_images():
    """An image per law built with that law alone: the code and static memory the library
    takes in it."""
    target = ROOT / "target" / "firmware-laws"
    out = {}
    for name, features in [(c, [FEATURE[c]]) for c in models.CONTROLLERS]:
        board.build(features=features, target_dir=target)
        lib = target / board.TARGET / "firmware" / "libsmc_laws_c.a"
        dest = target / "images" / name
        subprocess.run(["make", "--quiet", "-C", str(ROOT / "firmware"), f"M4_LIB={lib}", f"OUT={dest}",
                        f"{dest}/replay-m4.elf"], check=True)
        out[name] = library_sizes(dest / "replay-m4.map")
    return out


def rows(per_step, images):
    """One row per law: instructions per step (mean, max), the lower bound on the share of
    the sample period (a Cortex-M4 takes at least one cycle per instruction), and the code
    and static memory the library takes with that law alone (None without the images)."""
    out = []
    for c in models.CONTROLLERS:
        n = np.concatenate([per_step[c, s] for s in record.SCENARIOS])
        share = n.max() / (MHZ * 1e6 * PERIOD)
        sizes = images[c] if images else (None, None)
        out.append((c, int(round(n.mean())), int(n.max()), share, *sizes))
    return out


def table(per_step, per_step_m7, images, stack):
    lines = [f"| law | M4F: instructions per step, mean | max | at least this share of {PERIOD * 1e3:g} ms at {MHZ} MHz | "
             "library code [bytes] | library static memory [bytes] | stack per step [bytes] "
             "| M7, double FPU: instructions per step, mean | max |",
             "|---|---|---|---|---|---|---|---|---|"]
    for (c, mean, top, share, code, static), m7 in zip(rows(per_step, images), rows(per_step_m7, None)):
        lines.append(f"| {c} | {mean} | {top} | {share:.1%} | {code} | {static} | {stack[c]} | {m7[1]} | {m7[2]} |")
    return lines
