"""Benchmark (not a test) of the packaged FMUs' portable builds against each other: the
closed loop of the C importer (fmu-tests/harness/loop.c, which times its loop of FMI calls)
with the linux64 libraries, and built with mingw with the win64 DLLs under Wine, which runs
the DLL's code on this processor as it is. Prints a Markdown table; scripts/bench.sh adds it
to the bench block (docs/performance.md). Each figure is the fastest of REPS runs, the platforms alternating."""

import re
import sys

from smcstudy import ROOT

sys.path.insert(0, str(ROOT / "fmu-tests"))
import test_platforms as tp  # noqa: E402  (its importer build and config are the tests')

REPS = 15
CONTROLLERS = ["SMC", "FuzzySMC"]


def loop_ns(controller, platform, cfg):
    """One run of the importer on `cfg`: its loop's time per communication step [ns]."""
    r = tp.run_importer(platform, 2, cfg, tp.WORK / f"bench_{controller}_{platform}.txt")
    found = re.search(r"loop: ([\d.]+) ns per communication step", r.stdout)
    if r.returncode != 0 or not found:
        sys.exit(f"{platform} {controller}: the importer failed: {r.stdout}{r.stderr}")
    return float(found.group(1))


def main(argv=()):
    from smcstudy.core.cli import Parser
    Parser(prog="python -m smcstudy bench-platforms",
           description="The closed loop in the C importer, linux64 and win64 under Wine; "
                       "prints the table (scripts/bench.sh appends it to the bench block).").parse_args(argv)
    lines = ["| closed loop SphericalMotor + controller, 8 s at 1 ms, through the C importer | "
             "linux64 (gcc importer) [ns per step] | win64 under Wine (mingw importer) [ns per step] | "
             "win64 / linux64 |", "|---|---|---|---|"]
    for c in CONTROLLERS:
        # One config (and unpacked FMUs) per platform, made before the timed runs.
        cfgs = {p: tp.config(c, "nominal", p, 2) for p in ("linux64", "win64")}
        best = {p: float("inf") for p in cfgs}
        for _ in range(REPS):
            for platform, cfg in cfgs.items():
                best[platform] = min(best[platform], loop_ns(c, platform, cfg))
        lin, win = best["linux64"], best["win64"]
        lines.append(f"| {c} | {lin:.0f} | {win:.0f} | {win / lin:.3f} |")
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
