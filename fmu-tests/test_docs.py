"""The repository's documentation: README is a front page over docs/, every link resolves
inside the repository, nothing points outside it, and every generated block is exactly what
its generator last wrote (results/blocks/NAME.md)."""

import pathlib
import re
import subprocess
import sys

import pytest

from smcstudy.reports import capabilities, readme, stamp

ROOT = readme.ROOT
PAGES = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))


def test_readme_is_a_front_page():
    """A newcomer's page: short, no line over 120 characters, the two commands and the answer
    on the first screen (within its first 50 lines), every term it uses in the glossary."""
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 150
    long = [(i + 1, len(x)) for i, x in enumerate(lines) if len(x) > 120]
    assert not long, f"README lines over 120 characters: {long}"
    first = "\n".join(lines[:50])
    assert "./scripts/run.sh" in first and "./scripts/test.sh" in first and "## The answer" in first
    answer = readme.block("answer") or ""
    verdicts = [x for x in answer.splitlines() if x.startswith("| [")]
    assert 0 < len(verdicts) <= 10, "The answer: one line per verdict, at most ten"
    glossary = (ROOT / "docs" / "glossary.md").read_text()
    for term in ("the drive", "front", "held-out", "TV", "yardstick", "floor", "ulp", "Gauss-Seidel",
                 "digest", "hostile importer", "cross-check tree", "SSP", "container FMU", "mu"):
        assert f"| {term}" in glossary or f", {term}" in glossary, f"docs/glossary.md lacks '{term}'"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_relative_link_resolves(page):
    text = page.read_text()
    for target in re.findall(r"\[[^\]\n]+\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if re.match(r"[a-z]+:", target):
            continue
        assert (page.parent / target).resolve().exists(), f"{page.name}: {target}"


def tracked_tops():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return {f.split("/")[0] for f in files}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_backticked_repository_path_exists(page):
    """A path in backticks that starts at a tracked top-level file or folder (src/..., docs/...,
    Cargo.toml) names something tracked; placeholders (<Model>, *, {a,b}) and what .gitignore
    names (target/, results/traces/: written by the jobs, not committed) are left out. Tracked,
    not merely present: a clean clone has only what is tracked."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    tracked = set(files) | {str(pathlib.PurePosixPath(f).parents[i]) for f in files
                            for i in range(len(pathlib.PurePosixPath(f).parents) - 1)}
    tops, missing = tracked_tops(), []
    for span in re.findall(r"`([^`\n]+)`", page.read_text()):
        for word in span.split():
            path = word.strip(".,;:()'\"")
            if path.split("/")[0] not in tops or re.search(r"[<>*{}$\[\]]", path):
                continue
            if not ("/" in path or "." in path) or path.rstrip("/") in tracked:
                continue
            ignored = subprocess.run(["git", "check-ignore", "-q", path], cwd=ROOT).returncode == 0
            if not ignored:
                missing.append(path)
    assert not missing, f"{page.name}: {missing}"


def test_nothing_points_outside_the_repository():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    texts = [f for f in files if f.endswith((".md", ".rs", ".py", ".sh", ".toml", ".xml", ".txt")) and (ROOT / f).exists()]
    bad = [f for f in texts if re.search(r"\.\./shared|SPEC\.md", (ROOT / f).read_text(errors="replace"))
           and f != "fmu-tests/test_docs.py"]
    assert not bad, bad


# How each block is made: the main job's study and sweep, the benchmarks, the capabilities.
MAKERS = {"study": "./scripts/run.sh", "sweep": "./scripts/run.sh", "bench": "scripts/bench.sh",
          "sweep-bench": "python -m smcstudy bench-sweep", "capabilities": "python -m smcstudy capabilities",
          "cross-check": "python -m smcstudy cross-check --check",
          "checkers": "python -m smcstudy checkers --tools DIR (DIR: fmuCheck and fmusim, docs/conformance.md)",
          "answer": "./scripts/run.sh"}


@pytest.mark.parametrize("name", sorted(readme.WHERE))
def test_generated_blocks_are_what_their_generators_wrote(name):
    kept = readme.BLOCKS / f"{name}.md"
    assert kept.exists(), f"no {kept}: run {MAKERS[name]}"
    assert readme.block(name) == kept.read_text().rstrip("\n"), (
        f"the {name} block of {readme.WHERE[name].name} differs from results/blocks/{name}.md: regenerate it "
        f"({MAKERS[name]}) instead of editing it")


@pytest.mark.parametrize("name", sorted(readme.WHERE))
def test_every_block_was_made_from_the_fmus_this_checkout_builds(name):
    """Each block ends in the digest of the FMUs it was made from (stamp.py): the slow ones
    (the study, the sweep, the benchmarks) must be rerun whenever the FMUs change."""
    carried = stamp.of(readme.block(name) or "")
    assert carried is not None, f"the {name} block carries no stamp: rerun {MAKERS[name]}"
    assert carried == stamp.digest(), (
        f"the {name} block was made from other FMUs (digest {carried}, these {stamp.digest()}): rerun {MAKERS[name]}")


def test_the_cheap_block_is_its_generator_output_now():
    """The capability table, regenerated from the packaged FMUs, is the block to the byte."""
    assert readme.block("capabilities") == stamp.stamped(capabilities.table()).strip()


COMMANDS = sorted(__import__("smcstudy.__main__", fromlist=["COMMANDS"]).COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_cli_command_answers_help_without_running(command):
    before = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
    r = subprocess.run([sys.executable, "-m", "smcstudy", command, "--help"], cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and "usage" in r.stdout.lower(), (r.returncode, r.stdout[-300:], r.stderr[-300:])
    after = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True).stdout
    assert after == before, "--help wrote files"


def test_the_sweep_benchmark_still_runs():
    """The slow generator at its smallest (a few runs, one law): it runs and makes its table."""
    r = subprocess.run([sys.executable, "-m", "smcstudy", "bench-sweep", "--tiny"], cwd=ROOT, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "SMC, ideal loop: sweep run / its C-only loops (its loop, and its probe if it tracked) = " in r.stdout
    assert "SMC, drive loop: sweep run / its C-only loops (its loop, and its probe if it tracked) = " in r.stdout
    assert "| container stepped in C over the whole run |" in r.stdout


def test_the_sweep_benchmark_block_measured_this_code():
    """The sweep benchmark names the digest of the code whose cost it measured (the compiled
    loop, the worker, the metrics, the runner, itself): a change to any of them makes the
    block stale until `python -m smcstudy bench-sweep` is rerun."""
    from smcstudy.bench import sweep_bench
    m = sweep_bench.CODE_MARK.search(readme.block("sweep-bench") or "")
    assert m, "the sweep-bench block names no code digest: rerun python -m smcstudy bench-sweep"
    assert m.group(1) == sweep_bench.code_digest(), (
        f"the sweep-bench block measured other code ({m.group(1)}, now {sweep_bench.code_digest()}): "
        "rerun python -m smcstudy bench-sweep")
