"""The downloadable FMU set (python -m smcstudy dist) and the CHANGELOG it carries: every FMU
with a checksum that verifies, the docs as HTML, the crate's version; an interface change
without a CHANGELOG entry fails."""

import hashlib
import re
import zipfile

from smcstudy.core import cosim, models
from smcstudy.reports import dist

CHANGELOG = cosim.ROOT / "CHANGELOG.md"


def test_the_set_holds_every_fmu_with_its_checksum_and_the_docs(tmp_path):
    out = dist.write(tmp_path / "set")
    sums = (out / "SHA256SUMS").read_text().splitlines()
    assert len(sums) == 2 * len(models.ALL)
    for line in sums:
        digest, rel = line.split("  ")
        assert hashlib.sha256((out / rel).read_bytes()).hexdigest() == digest, rel
    for page in dist.PAGES:
        html = (out / "docs" / f"{dist.stem(page)}.html").read_text()
        assert "<table>" in html or "<p>" in html
        assert not re.search(r'href="[^":#]+\.md', html), f"{page}: a link to a .md page"
    assert (out / "CHANGELOG.md").read_text() == CHANGELOG.read_text()


def test_every_fmu_carries_its_icon_and_license_where_its_version_puts_them():
    for name in models.ALL:
        for path, icon, lic in ((cosim.fmu(name), "model.png", "documentation/LICENSE.txt"),
                                (cosim.fmu(name, 3), "terminalsAndIcons/icon.png",
                                 "documentation/licenses/license.txt")):
            with zipfile.ZipFile(path) as z:
                png = z.read(icon)
                assert png[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(png[16:20], "big") >= 100, path
                md = z.read("modelDescription.xml").decode()
                assert lic in z.namelist() and f"see {lic}" in md, path


def test_the_changelog_has_an_entry_for_this_version_and_these_interfaces():
    text = CHANGELOG.read_text()
    newest = re.search(r"^## (\S+)\n\nInterfaces digest: `([0-9a-f]{16})`", text, re.M)
    assert newest, "the CHANGELOG's newest entry names its version and interfaces digest"
    assert newest.group(1) == dist.version(), "Cargo.toml's version has no CHANGELOG entry"
    assert newest.group(2) == dist.interfaces_digest(), (
        f"modelDescription/ changed (digest {dist.interfaces_digest()}) since the CHANGELOG's entry for "
        f"{newest.group(1)}: add an entry (and a new version) for the change")
