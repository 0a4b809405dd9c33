"""Rewrites a generated block of README.md or a page of docs/: the lines between
`<!-- NAME:begin -->` and `<!-- NAME:end -->`, so that the numbers shown are the ones a run
produced. Each block ends in the stamp of the FMUs it was made from (`stamp.py`) and is also
kept in results/blocks/NAME.md (the one copy of each table outside its page), which the tests
compare with the block and the stamp with the FMUs this checkout builds.

    python -m smcstudy block NAME FILE [DOC]    # the block NAME of DOC (default: its page) from FILE
"""

import pathlib
import re

from smcstudy import ROOT
from smcstudy.reports import stamp

README = ROOT / "README.md"
DOCS = ROOT / "docs"
BLOCKS = ROOT / "results" / "blocks"
# Where each generated block lives.
WHERE = {"capabilities": DOCS / "platforms.md", "study": DOCS / "results.md", "answer": README,
         "sweep": DOCS / "sweep.md",
         "sweep-bench": DOCS / "sweep.md", "bench": DOCS / "performance.md",
         "cross-check": DOCS / "conformance.md", "checkers": DOCS / "conformance.md",
         "firmware": DOCS / "firmware.md"}


def pattern(name):
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    # An empty block (begin and end on consecutive lines, as a new page starts) matches too.
    return begin, end, re.compile(re.escape(begin) + r"\n(?:(.*?)\n)?" + re.escape(end), re.S)


def replace_block(name, text, path=None):
    path = path or WHERE[name]
    src = path.read_text()
    begin, end, pat = pattern(name)
    if not pat.search(src):
        raise ValueError(f"{path} has no block {begin} ... {end}")
    body = stamp.stamped(text).strip()
    path.write_text(pat.sub(lambda _: f"{begin}\n{body}\n{end}", src))
    BLOCKS.mkdir(parents=True, exist_ok=True)
    (BLOCKS / f"{name}.md").write_text(body + "\n")


def emit(name, text, to_stdout=False):
    """A generator command's last step: print the block (--print) or rewrite it in its page."""
    if to_stdout:
        print(text)
    else:
        replace_block(name, text)
        print(f"{WHERE[name].relative_to(ROOT)}: the {name} block rewritten")


def block(name, path=None):
    """The text of block `name` as it stands in its file."""
    m = pattern(name)[2].search((path or WHERE[name]).read_text())
    return (m.group(1) or "") if m else None


def main(argv):
    from smcstudy.core.cli import Parser
    p = Parser(prog="python -m smcstudy block", description="Rewrites generated block NAME from FILE.")
    p.add_argument("name", choices=sorted(WHERE))
    p.add_argument("file", type=pathlib.Path)
    p.add_argument("doc", type=pathlib.Path, nargs="?", help="the page (default: the block's own)")
    args = p.parse_args(argv)
    if not args.file.is_file():
        p.error(f"{args.file} is not a file")
    replace_block(args.name, args.file.read_text(), args.doc)


if __name__ == "__main__":
    import sys
    main(sys.argv[1:])
