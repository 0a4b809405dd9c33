"""The compiled kernels of native.c (the FMU's per-step loop, the exactly rounded sum),
built once per source and compiler with the host C compiler ($CC, else cc) into
target/native/<digest>/ and loaded through cffi's ABI mode. A Dask worker gets the built
library's bytes from the client (sweep/worker.LoopFMUs) and loads them with load()."""

import hashlib
import math
import os
import pathlib
import shutil
import subprocess

import cffi
import numpy as np

from smcstudy import ROOT

SOURCE = pathlib.Path(__file__).with_name("native.c")
# No fast-math and no contraction into fused multiply-adds: the loop's t_k = k step must
# round as Python's does.
FLAGS = ["-O2", "-std=c11", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math"]
CDEF = """
long smc_loop(void *do_step, void *get_real, void *component, long n, double step,
              const unsigned int *vr, size_t nvr, double *out, int *status, int *which);
int smc_exact_sum(const double *x, size_t n, unsigned int *digits, int *top);
"""
FFI = cffi.FFI()
FFI.cdef(CDEF)
_lib = None


class NativeError(RuntimeError):
    """The kernels could not be built (no C compiler, or it failed)."""


def compiler():
    return os.environ.get("CC", "cc")


def _version(cc):
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise NativeError(f"no C compiler {cc!r} to build {SOURCE.name} ({e}); set CC or install gcc") from None
    return out.stdout.splitlines()[0] if out.returncode == 0 and out.stdout else cc


def build():
    """The built library's path, compiled if this source, compiler and flags have none yet."""
    cc = compiler()
    digest = hashlib.sha256("\0".join([SOURCE.read_text(), _version(cc), *FLAGS]).encode()).hexdigest()[:16]
    path = ROOT / "target" / "native" / digest / "libsmcnative.so"
    if path.is_file():
        return path
    tmp = path.parent.with_name(f"{digest}.tmp{os.getpid()}")
    tmp.mkdir(parents=True, exist_ok=True)
    out = subprocess.run([cc, *FLAGS, "-o", str(tmp / path.name), str(SOURCE), "-lm"],
                         capture_output=True, text=True, timeout=300)
    if out.returncode != 0:
        shutil.rmtree(tmp, ignore_errors=True)
        raise NativeError(f"{cc} could not build {SOURCE.name}: {out.stderr.strip()[:500]}")
    try:
        tmp.rename(path.parent)
    except OSError:  # another process built it first
        shutil.rmtree(tmp, ignore_errors=True)
    return path


def load(path):
    """Loads the library at `path` (a worker's copy of the client's build)."""
    global _lib
    _lib = FFI.dlopen(str(path))
    return _lib


def lib():
    """The loaded kernels (built and loaded here on first use, unless load() came first)."""
    return _lib if _lib is not None else load(build())


CHUNKS = 68
_SCALE = 1 << 1074  # the integer counts units of 2^-1074, the least subnormal
_DIGITS = FFI.new(f"unsigned int[{CHUNKS}]")
_TOP = FFI.new("int *")


def fsum(x):
    """The exactly rounded sum of the values of x (any shape): math.fsum's result, at C speed
    (the exact integer sum from smc_exact_sum, rounded once by Python's correctly rounded int
    division). Non-finite values and magnitudes near the doubles' largest go to math.fsum
    itself, for its answer or its error."""
    a = np.ascontiguousarray(x, dtype=float).ravel()
    if lib().smc_exact_sum(FFI.cast("double *", FFI.from_buffer(a)), a.size, _DIGITS, _TOP) == 0:
        total = int.from_bytes(FFI.buffer(_DIGITS), "little") + (_TOP[0] << (32 * CHUNKS))
        return total / _SCALE
    return math.fsum(a.tolist())
