"""python -m smcstudy cross-check [--out DIR] [--check]: writes the FMI Cross-Check tree
(tree.py) and, with --check, runs the checks on it (checks.py) and rewrites their table in
docs/conformance.md. The command sits apart from both, so that neither imports the other's
caller."""

import pathlib
import sys

from smcstudy.core import cosim
from smcstudy.core.cli import Parser
from smcstudy.crosscheck import tree
from smcstudy.crosscheck.tree import MODELS, OUT


def parse(argv):
    p = Parser(prog="python -m smcstudy cross-check", description=tree.__doc__.split("\n\n")[0])
    p.add_argument("--out", type=pathlib.Path, default=OUT, help="the submission's root (fmus/ goes under it)")
    p.add_argument("--check", action="store_true",
                   help="then run the validator, fmpy's cross-check and the C importer (linux64, win64 under "
                        "Wine) on it and write the table of docs/conformance.md")
    a = p.parse_args(argv)
    if a.out.exists() and not a.out.is_dir():
        p.error(f"--out {a.out} is not a folder")
    if a.check:
        from smcstudy.crosscheck import checks
        if checks.missing_tools():
            p.error(f"--check needs {', '.join(checks.missing_tools())} (scripts/toolchains.sh test installs them)")
    missing = [m for m in MODELS if not (cosim.FMU_DIR / f"{m}.fmu").is_file()]
    if missing:
        p.error(f"{', '.join(missing)} not packaged in {cosim.FMU_DIR}: run `cargo run --release --bin package`")
    return a



def main(argv):
    args = parse(argv)
    say = lambda s: print(s, flush=True)  # noqa: E731
    say(f"== the FMI Cross-Check submission into {args.out}")
    tree.write(args.out, say)
    if args.check:
        from smcstudy.crosscheck import checks
        from smcstudy.reports import readme
        say("== the checks on it")
        rows, validation = checks.run_all(args.out, say)
        readme.replace_block("cross-check", checks.table(rows, validation))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
