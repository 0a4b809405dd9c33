"""The committed results reproduce on any x86_64 CPU: a sample of the sweep's and the
study's rows, rerun in a process whose CPU dispatch is narrowed to x86-64-v2 (NumPy's SIMD
paths through NPY_DISABLE_CPU_FEATURES; glibc's FMA and AVX2 paths of its maths functions
through GLIBC_TUNABLES), give the committed bytes; and the narrowing takes effect."""

import math
import os
import subprocess
import sys

import rerun_rows
from test_sweep_replay import sample_ids

NARROWED = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
            "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"}
STUDY_SAMPLE = ["SMC/nominal", "FuzzySMC/uncertain_smooth", "PDParallelSMC/uncertain", "ComputedTorque/nominal"]
PROBE = ("import math, sys; from numpy._core._multiarray_umath import __cpu_features__ as f; "
         "print(int(bool(f.get('X86_V3'))), hash(tuple(math.sin(1e-3 * k + 0.1) for k in range(200000))))")


def narrowed(args, timeout=600):
    env = {**os.environ, **NARROWED}
    r = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=timeout, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout.splitlines()


def plain(args):
    env = {k: v for k, v in os.environ.items() if k not in NARROWED}
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=120, env=env,
                          check=True).stdout.split()


def test_the_narrowing_takes_effect():
    """NumPy then has no x86-64-v3 path; on a CPU with FMA, glibc's sin then takes its other
    path (whose last bits differ somewhere in 200000 values)."""
    v3, sin_narrowed = narrowed(["-c", PROBE])[0].split()
    assert v3 == "0"
    has_fma = " fma " in open("/proc/cpuinfo").read().replace("\n", " ")
    _, sin_plain = plain(["-c", PROBE])
    assert (sin_narrowed != sin_plain) == has_fma or not has_fma


def test_sweep_rows_reproduce_with_the_cpu_dispatch_narrowed():
    lines, rows = rerun_rows.committed(rerun_rows.SWEEP_ROWS)
    ids = sample_ids(rows)
    got = narrowed([rerun_rows.__file__, "sweep", *ids])
    want = [next(x for x in lines if x.startswith(i + ",")) for i in ids]
    assert len(got) == len(want)
    for i, g, w in zip(ids, got, want):
        assert g == w, f"{i}: narrowed rerun differs from the committed row"


def test_study_rows_reproduce_with_the_cpu_dispatch_narrowed():
    lines, _ = rerun_rows.committed(rerun_rows.STUDY_ROWS)
    got = narrowed([rerun_rows.__file__, "study", *STUDY_SAMPLE])
    for key, g in zip(STUDY_SAMPLE, got):
        c, s = key.split("/")
        want = [x for x in lines if x.startswith(f"{c},{s},")]
        assert [g] == want, f"{key}: narrowed rerun differs from the committed row"


def test_gains_are_short_decimals():
    """Every gain in the committed runs is a decimal of at most 3 significant digits."""
    _, rows = rerun_rows.committed(rerun_rows.SWEEP_ROWS)
    for r in rows:
        for g in ("K", "phi", "Ka", "Kb", "Kf", "Ge"):
            x = float(r[g])
            if not math.isnan(x):
                assert float(f"{x:.3g}") == x and len(r[g]) <= 12, (r["run_id"], g, r[g])
