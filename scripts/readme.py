"""Rewrites a generated block of README.md: the lines between `<!-- NAME:begin -->` and
`<!-- NAME:end -->`, so that the numbers README shows are the ones a run produced."""

import pathlib
import re

README = pathlib.Path(__file__).resolve().parent.parent / "README.md"


def replace_block(name, text, path=README):
    src = path.read_text()
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if not pattern.search(src):
        raise ValueError(f"{path} has no block {begin} ... {end}")
    path.write_text(pattern.sub(lambda _: f"{begin}\n{text.strip()}\n{end}", src))


if __name__ == "__main__":
    import sys
    replace_block(sys.argv[1], pathlib.Path(sys.argv[2]).read_text())
