"""Builds the firmware C library and the replay program (host and Cortex-M4F), and runs the
replay there: the host binary directly, the board image under qemu-system-arm's mps2-an386
(a Cortex-M4 with its single-precision FPU) with semihosting for the files."""

import os
import pathlib
import shutil
import subprocess

from smcstudy import ROOT

OUT = ROOT / "target" / "firmware-c"
HOST = OUT / "replay-host"
M4 = OUT / "replay-m4.elf"
TARGET = "thumbv7em-none-eabihf"
MACHINE = "mps2-an386"
# A step's replay must end: the slowest law's 8000 steps take seconds under the emulator.
TIMEOUT = 600


def missing_tools():
    """The programs a board run needs that are not on PATH."""
    return [t for t in ("qemu-system-arm", "arm-none-eabi-gcc", "make", "cc") if shutil.which(t) is None]


def build(features=None, target_dir=None):
    """The library for the host and the board, then the replay programs (firmware/Makefile).
    `features`: only those laws in the board library (the size table); into `target_dir`."""
    cargo = ["cargo", "build", "--quiet", "-p", "smc-laws-c", "--profile", "firmware"]
    if features is not None:
        cargo += ["--no-default-features", "--features", ",".join(features)]
    env = dict(os.environ)
    if target_dir is not None:
        env["CARGO_TARGET_DIR"] = str(target_dir)
    subprocess.run(cargo + ["--target", TARGET], cwd=ROOT, check=True, env=env)
    if features is None:
        subprocess.run(cargo, cwd=ROOT, check=True, env=env)
        subprocess.run(["make", "--quiet", "-C", str(ROOT / "firmware")], check=True)


def qemu(elf, args, icount=None, timeout=TIMEOUT, **kw):
    """The command line that runs `elf` on the board with `args` as its argv[1:]."""
    semi = ",".join(["enable=on", "target=native", f"arg={elf.name}"] + [f"arg={a}" for a in args])
    cmd = ["qemu-system-arm", "-M", MACHINE, "-nographic", "-monitor", "none", "-serial", "none",
           "-semihosting-config", semi, "-kernel", str(elf)]
    if icount is not None:
        cmd += ["-icount", f"shift={icount},align=off,sleep=off"]
    return cmd


def run(where, replay, workdir, ticks=False):
    """Runs the replay file bytes `replay` on `where` ("host" or "m4") in `workdir`; returns
    the output bytes (and the tick bytes with `ticks`, board only)."""
    workdir = pathlib.Path(workdir)
    (workdir / "in.bin").write_bytes(replay)
    args = ["in.bin", "out.bin"] + (["ticks.bin"] if ticks else [])
    cmd = [str(HOST)] + args if where == "host" else qemu(M4, args, icount=ICOUNT if ticks else None)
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
