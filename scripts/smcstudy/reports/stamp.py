"""What the results were made from. A commit cannot name itself (its hash depends on the
results it holds), so a result names the FMUs that made it, by one digest: the SHA-256 over
the listing of each packaged FMU's own SHA-256 (`results/stamp.json`'s "fmus"), which the
FMUs this checkout builds give again. Text blocks carry it in a comment line; `results/stamp.json` lists every
file the main job wrote with its SHA-256 and that digest, for files that cannot carry a line
(CSV, PNG)."""

import hashlib
import json
import re

from smcstudy import ROOT
from smcstudy.core import cosim, models

MODELS = models.ALL
MARK = re.compile(r"<!-- made from the FMUs of digest ([0-9a-f]{16}) -->")


def fmu_digests():
    """SHA-256 of every model's packaged FMU (FMI 2.0 and 3.0), by path under target/fmu/: the
    study, the engines, the sweep's containers and the benchmarks all run these."""
    files = [cosim.FMU_DIR / d / f"{m}.fmu" for d in ("", "3.0") for m in MODELS]
    return {str(f.relative_to(cosim.FMU_DIR)): hashlib.sha256(f.read_bytes()).hexdigest() for f in files}


def listing(digests):
    return json.dumps(digests, indent=1, sort_keys=True) + "\n"


def digest(digests=None):
    """The one digest of a set of FMUs (default: the packaged ones), 16 hex digits."""
    return hashlib.sha256(listing(digests or fmu_digests()).encode()).hexdigest()[:16]


def line(digests=None):
    return f"<!-- made from the FMUs of digest {digest(digests)} -->"


def stamped(text):
    """`text` with its stamp as the last line (an earlier stamp replaced)."""
    body = MARK.sub("", text).rstrip("\n")
    return body + "\n" + line() + "\n"


def of(text):
    """The digest a text carries, or None."""
    m = MARK.search(text)
    return m.group(1) if m else None


def write_manifest(results, files):
    """results/stamp.json: the FMUs' digests and the SHA-256 of each file the main job wrote."""
    entries = {str(f.relative_to(results)): hashlib.sha256(f.read_bytes()).hexdigest() for f in sorted(files)}
    body = {"fmus": fmu_digests(), "digest": digest(), "files": entries}
    (results / "stamp.json").write_text(json.dumps(body, indent=1, sort_keys=True) + "\n")
