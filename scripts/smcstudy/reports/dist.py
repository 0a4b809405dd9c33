"""The downloadable FMU set: target/dist/smc-fmu-<version>/ with every packaged FMU (FMI 2.0
and 3.0), their SHA256SUMS, README and docs/ as HTML, the CHANGELOG and the license. The
version is the crate's (Cargo.toml); the folder is made anew from target/fmu/ each time."""

import hashlib
import re
import shutil
import sys

from smcstudy import ROOT, crate_version
from smcstudy.core import cosim, models

DIST = ROOT / "target" / "dist"
PAGES = ["README.md", "CHANGELOG.md"] + [f"docs/{p.name}" for p in sorted((ROOT / "docs").glob("*.md"))]


def version():
    return crate_version()


def interfaces_digest():
    """The 16 hex digits of SHA-256 over every modelDescription/<Model>.xml (name and bytes): the
    CHANGELOG's newest entry names it, so an interface changed without an entry fails a test."""
    h = hashlib.sha256()
    for xml in sorted((ROOT / "modelDescription").glob("*.xml")):
        h.update(xml.name.encode() + b"\0" + xml.read_bytes())
    return h.hexdigest()[:16]


def fmus():
    """(path in the set, packaged file) of every model's FMI 2.0 and FMI 3.0 FMU."""
    try:
        return [(f"fmi{fmi}/{name}.fmu", cosim.fmu(name, fmi)) for name in models.ALL for fmi in (2, 3)]
    except FileNotFoundError as e:
        raise SystemExit(f"smcstudy dist: error: {e}")


def html(markdown_text, title):
    """One page as HTML; links between the pages point at their HTML twins."""
    import markdown
    body = markdown.markdown(markdown_text, extensions=["tables", "fenced_code"])
    body = re.sub(r'href="([^":#]+)\.md(#[^"]*)?"', lambda m: f'href="{m.group(1)}.html{m.group(2) or ""}"', body)
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{title}</title></head>\n"
            f"<body>\n{body}\n</body></html>\n")


def write(out=None):
    """Writes the set; returns its folder."""
    listed = fmus()
    out = out or DIST / f"smc-fmu-{version()}"
    if out.exists():
        shutil.rmtree(out)
    sums = []
    for rel, src in listed:
        dst = out / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dst)
        sums.append(f"{hashlib.sha256(dst.read_bytes()).hexdigest()}  {rel}")
    (out / "SHA256SUMS").write_text("\n".join(sums) + "\n")
    for page in PAGES:
        src = ROOT / page
        dst = out / "docs" / (stem(page) + ".html")
        dst.parent.mkdir(parents=True, exist_ok=True)
        text = src.read_text()
        if page.startswith("docs/"):
            text = text.replace("](../README.md", "](README.md")
        else:
            text = text.replace("](docs/", "](")
        dst.write_text(html(text, stem(page)))
    shutil.copyfile(ROOT / "CHANGELOG.md", out / "CHANGELOG.md")
    shutil.copyfile(ROOT / "LICENSE", out / "LICENSE")
    return out


def stem(page):
    return page.rsplit("/", 1)[-1].removesuffix(".md")


def main(argv):
    from smcstudy.core.cli import Parser
    p = Parser(prog="python -m smcstudy dist",
               description="The downloadable FMU set, target/dist/smc-fmu-<version>/, from target/fmu/.")
    p.parse_args(argv)
    out = write()
    print(f"wrote {out.relative_to(ROOT)}/: {len(fmus())} FMUs, SHA256SUMS, {len(PAGES)} pages as HTML, "
          "CHANGELOG.md, LICENSE")


if __name__ == "__main__":
    main(sys.argv[1:])
