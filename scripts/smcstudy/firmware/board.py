"""Builds the firmware C library and the replay program for the host and two boards, and runs
the replay there: the host binary directly, a board image under qemu-system-arm with
semihosting for the files. The boards: mps2-an386, a Cortex-M4 with its single-precision FPU
(double arithmetic in software), and mps2-an500, a Cortex-M7 with a double-precision FPU (the
library built with target-cpu=cortex-m7, so doubles run on the FPU)."""

import os
import pathlib
import shutil
import subprocess

from smcstudy import ROOT

OUT = ROOT / "target" / "firmware-c"
HOST = OUT / "replay-host"
M4 = OUT / "replay-m4.elf"
M7 = OUT / "replay-m7.elf"
TARGET = "thumbv7em-none-eabihf"
MACHINE = "mps2-an386"
# Each board: its image and qemu's machine.
BOARDS = {"m4": (M4, MACHINE), "m7": (M7, "mps2-an500")}
# The Cortex-M7 build's own target directory: its flags differ from the M4 build's.
M7_TARGET_DIR = ROOT / "target" / "firmware-m7"
M7_RUSTFLAGS = "-C target-cpu=cortex-m7 -C llvm-args=-vectorize-slp=false"
# A step's replay must end: the slowest law's 8000 steps take seconds under the emulator.
TIMEOUT = 600


def missing_tools():
    """The programs a board run needs that are not on PATH."""
    return [t for t in ("qemu-system-arm", "arm-none-eabi-gcc", "make", "cc") if shutil.which(t) is None]


def build(features=None, target_dir=None, boards=("m4", "m7")):
    """The library for the boards and the host, then the replay programs (firmware/Makefile).
    `features`: only those laws in the M4F library (the size table); into `target_dir`.
    `boards`: which board images to make besides the host's (the tests make the M4F's)."""
    # `cargo rustc --crate-type staticlib`: the static library alone, which cargo then
    # builds with the profile's whole-program LTO (it leaves LTO out when an rlib is built too).
    cargo = ["cargo", "rustc", "--quiet", "-p", "smc-laws-c", "--profile", "firmware", "--crate-type", "staticlib"]
    if features is not None:
        cargo += ["--no-default-features", "--features", ",".join(features)]
    env = dict(os.environ)
    if target_dir is not None:
        env["CARGO_TARGET_DIR"] = str(target_dir)
    subprocess.run(cargo[:3] + ["--target", TARGET] + cargo[3:], cwd=ROOT, check=True, env=env)
    if features is not None:
        return
    # The host library without LTO (`cargo build` makes the rlib too): size does not matter
    # there, and LTO over std would cost the tests half a minute.
    subprocess.run(["cargo", "build", "--quiet", "-p", "smc-laws-c", "--profile", "firmware"], cwd=ROOT,
                   check=True, env=env)
    if "m7" in boards:
        # (The target's own variable: it replaces .cargo/config.toml's flags, repeated here.)
        m7 = {**env, "CARGO_TARGET_DIR": str(M7_TARGET_DIR),
              "CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS": M7_RUSTFLAGS}
        subprocess.run(cargo[:3] + ["--target", TARGET] + cargo[3:], cwd=ROOT, check=True, env=m7)
    images = [str(HOST)] + [str(BOARDS[b][0]) for b in boards]
    subprocess.run(["make", "--quiet", "-C", str(ROOT / "firmware")] + images, check=True)


def qemu(elf, args, icount=None, machine=MACHINE):
    """The command line that runs `elf` on the board with `args` as its argv[1:]."""
    semi = ",".join(["enable=on", "target=native", f"arg={elf.name}"] + [f"arg={a}" for a in args])
    cmd = ["qemu-system-arm", "-M", machine, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", semi, "-kernel", str(elf)]
    if icount is not None:
        cmd += ["-icount", f"shift={icount},align=off,sleep=off"]
    return cmd


def run(where, replay, workdir, ticks=False):
    """Runs the replay file bytes `replay` on `where` ("host", "m4" or "m7") in `workdir`;
    returns the output bytes (and the tick bytes with `ticks`, boards only)."""
    workdir = pathlib.Path(workdir)
    (workdir / "in.bin").write_bytes(replay)
    args = ["in.bin", "out.bin"] + (["ticks.bin"] if ticks else [])
    if where == "host":
        cmd = [str(HOST)] + args
    else:
        elf, machine = BOARDS[where]
        cmd = qemu(elf, args, icount=ICOUNT if ticks else None, machine=machine)
    p = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=TIMEOUT)
    if p.returncode != 0:
        raise RuntimeError(f"{where} replay failed ({p.returncode}): {p.stderr.strip()}")
    out = (workdir / "out.bin").read_bytes()
    return (out, (workdir / "ticks.bin").read_bytes()) if ticks else out


# The emulator's clock under -icount: each instruction advances virtual time 2^ICOUNT ns,
# and the board's 25 MHz SysTick then ticks 2^ICOUNT / 40 times per instruction (25.6 at 10),
# so a tick count gives the instructions exactly (cost.py).
ICOUNT = 10
CLOCK_HZ = 25e6
