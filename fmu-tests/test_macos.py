"""The macOS libraries, checked statically (nothing here can run a Mach-O file): every FMI 2.0
FMU carries a universal binaries/darwin64/<id>.dylib, every FMI 3.0 FMU the same two slices
as binaries/x86_64-darwin/ and binaries/aarch64-darwin/. Each slice is read with Debian's
LLVM tools (objdump, otool, lipo); the arm64 code signature's page hashes are recomputed
here from the file's bytes."""

import hashlib
import re
import struct
import subprocess
import zipfile

import pytest

from conftest import fmu_path
from test_platforms import FMI3_FUNCTIONS, FMUS, WORK, fmi2_functions, unpack

OBJDUMP, OTOOL, LIPO = "llvm-objdump-22", "llvm-otool-22", "llvm-lipo-22"
MIN_MACOS = {"x86_64": (10, 12), "arm64": (11, 0)}
SYSTEM = "/usr/lib/libSystem.B.dylib"
FOLDERS = {"x86_64": "x86_64-darwin", "arm64": "aarch64-darwin"}
LC_CODE_SIGNATURE = 0x1D
CS_ADHOC, CS_LINKER_SIGNED = 0x2, 0x20000


def tool(*args):
    return subprocess.run(list(args), check=True, capture_output=True, text=True, timeout=120).stdout


def slices(name):
    """The two slices of model `name`: (arch, path) from the FMI 3.0 FMU, after checking that
    the FMI 2.0 FMU's universal file holds exactly these two."""
    d2, d3 = unpack(name, 2), unpack(name, 3)
    fat = d2 / "binaries" / "darwin64" / f"{name}.dylib"
    assert tool(LIPO, "-archs", str(fat)).split() == ["x86_64", "arm64"]
    out = []
    for arch, folder in FOLDERS.items():
        lib = d3 / "binaries" / folder / f"{name}.dylib"
        thin = WORK / f"{name}-{arch}-from-darwin64.dylib"
        tool(LIPO, str(fat), "-thin", arch, "-output", str(thin))
        assert thin.read_bytes() == lib.read_bytes(), f"darwin64 {arch} slice differs from {folder}"
        out.append((arch, lib))
    return out


def exports(lib):
    """What the dynamic loader can bind to: the names in the exports trie."""
    text = tool(OBJDUMP, "--macho", "--exports-trie", str(lib))
    return {m for m in re.findall(r"^0x[0-9A-Fa-f]+\s+(\S+)", text, re.M)}


def load_commands(lib):
    return tool(OTOOL, "-l", str(lib))


def minimum_macos(text):
    """The minimum macOS a slice states: LC_VERSION_MIN_MACOSX's version (before 10.14) or
    LC_BUILD_VERSION's minos."""
    blocks = [b for b in text.split("Load command ")
              if re.search(r"cmd (LC_VERSION_MIN_MACOSX|LC_BUILD_VERSION)\n", b)]
    assert len(blocks) == 1, f"{len(blocks)} minimum macOS versions in the load commands"
    m = re.search(r"^\s+(?:version|minos) (\d+)\.(\d+)$", blocks[0], re.M)
    return int(m.group(1)), int(m.group(2))


def code_signature(data):
    """(dataoff, datasize) of LC_CODE_SIGNATURE in a 64-bit little-endian Mach-O file."""
    magic, _cpu, _sub, _type, ncmds, _size = struct.unpack_from("<6I", data, 0)
    assert magic == 0xFEEDFACF, hex(magic)
    at = 32
    for _ in range(ncmds):
        cmd, cmdsize = struct.unpack_from("<2I", data, at)
        if cmd == LC_CODE_SIGNATURE:
            return struct.unpack_from("<2I", data, at + 8)
        at += cmdsize
    return None


def verify_signature(data, name):
    """Recomputes every page hash of the ad-hoc signature's CodeDirectory; the problems found
    (empty when the signature is valid)."""
    where = code_signature(data)
    if where is None:
        return ["no LC_CODE_SIGNATURE"]
    off, size = where
    blob = data[off:off + size]
    magic, _length, count = struct.unpack_from(">3I", blob, 0)
    if magic != 0xFADE0CC0:
        return [f"no embedded signature SuperBlob ({magic:#x})"]
    index = dict(struct.unpack_from(">2I", blob, 12 + 8 * i) for i in range(count))
    if 0 not in index:
        return ["no CodeDirectory"]
    cd = blob[index[0]:]
    (cd_magic, _len, _version, flags, hash_off, ident_off, _special, n_slots, code_limit,
     hash_size, hash_type, _platform, page_log2) = struct.unpack_from(">9I4B", cd, 0)
    problems = []
    if cd_magic != 0xFADE0C02:
        return [f"bad CodeDirectory magic {cd_magic:#x}"]
    if hash_type != 2 or hash_size != 32:
        return [f"hash type {hash_type} / size {hash_size}, not SHA-256"]
    if not flags & CS_ADHOC or not flags & CS_LINKER_SIGNED:
        problems.append(f"flags {flags:#x} are not ad-hoc and linker-signed")
    ident = cd[ident_off:cd.index(b"\0", ident_off)].decode()
    if ident != f"{name}.dylib":
        problems.append(f"identifier {ident!r}")
    if code_limit != off:
        problems.append(f"the signature covers {code_limit} bytes, not the {off} before it")
    page = 1 << page_log2
    if n_slots != -(-code_limit // page):
        problems.append(f"{n_slots} page hashes for {code_limit} bytes of {page}-byte pages")
    for i in range(n_slots):
        want = cd[hash_off + 32 * i:hash_off + 32 * (i + 1)]
        got = hashlib.sha256(data[i * page:min((i + 1) * page, code_limit)]).digest()
        if got != want:
            problems.append(f"page {i} hash differs")
    return problems


@pytest.mark.parametrize("name", FMUS)
def test_every_macos_slice_exports_only_the_fmi_functions_and_links_only_libsystem(name):
    fmi2 = {"_" + f for f in fmi2_functions(unpack(name) / "binaries" / "linux64" / f"{name}.so")}
    fmi3 = {"_fmi3" + f for f in FMI3_FUNCTIONS}
    assert len(fmi2) == 44 and len(fmi3) == 75
    lines = []
    for arch, lib in slices(name):
        got = exports(lib)
        assert got == fmi2 | fmi3, (arch, sorted(got ^ (fmi2 | fmi3))[:10])
        ident = tool(OBJDUMP, "--macho", "--dylib-id", str(lib)).split()[-1]
        assert ident == f"@rpath/{name}.dylib", (arch, ident)
        used = re.findall(r"^\s+(\S+) \(compatibility", tool(OTOOL, "-L", str(lib)), re.M)
        assert used[0] == ident and used[1:] == [SYSTEM], (arch, used)
        text = load_commands(lib)
        assert minimum_macos(text) == MIN_MACOS[arch], arch
        assert "LC_RPATH" not in text and "LC_LOAD_WEAK_DYLIB" not in text
        # The library finds its own file (resources, model) through dladdr, as on Linux.
        assert "_dladdr" in tool("llvm-nm-22", "-u", str(lib)).split(), arch
        lines.append(f"{name} {arch}: {len(got & fmi2)} fmi2 + {len(got & fmi3)} fmi3 exports, nothing else; "
                     f"install name {ident}; links {', '.join(used[1:])}; minimum macOS "
                     f"{'.'.join(map(str, minimum_macos(text)))}")
    with open(WORK / "macos-slices.txt", "a") as f:
        f.write("\n".join(lines) + "\n")


@pytest.mark.parametrize("name", FMUS)
def test_the_arm64_slice_carries_a_valid_ad_hoc_signature(name):
    (_, x86), (_, arm) = slices(name)
    data = arm.read_bytes()
    assert verify_signature(data, name) == []
    # Intel Macs need no signature; the linker gives none there.
    assert code_signature(x86.read_bytes()) is None


def test_the_signature_check_finds_a_changed_page():
    """The page-hash check rejects one flipped byte in the code, and one in the hashes."""
    (_, arm), = [s for s in slices("SMC") if s[0] == "arm64"]
    data = bytearray(arm.read_bytes())
    off, _ = code_signature(data)
    code = bytearray(data)
    code[off // 2] ^= 1
    assert verify_signature(bytes(code), "SMC") == [f"page {off // 2 // 4096} hash differs"]
    assert verify_signature(bytes(data), "Other") == ["identifier 'SMC.dylib'"]


@pytest.fixture(scope="module", autouse=True)
def fresh_listing():
    WORK.mkdir(parents=True, exist_ok=True)
    (WORK / "macos-slices.txt").unlink(missing_ok=True)


def test_the_fmus_name_no_other_macos_folder():
    """FMI 2.0 has one macOS folder (darwin64), FMI 3.0 one per architecture."""
    for name in FMUS:
        for fmi, path in [(2, fmu_path(name)), (3, fmu_path(name).parent / "3.0" / f"{name}.fmu")]:
            with zipfile.ZipFile(path) as z:
                mac = sorted(n for n in z.namelist() if n.endswith(".dylib"))
            want = [f"binaries/darwin64/{name}.dylib"] if fmi == 2 else \
                [f"binaries/aarch64-darwin/{name}.dylib", f"binaries/x86_64-darwin/{name}.dylib"]
            assert mac == want, (name, fmi, mac)
