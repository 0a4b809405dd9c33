"""The FMI Cross-Check submission (docs/conformance.md): `python -m smcstudy cross-check`
writes a tree, and the community's validator, fmpy's cross-check simulation and the C importer
in its cross-check mode (linux64, win64 under Wine) all pass on it; the references agree with
the FMUs; the tree's bytes repeat; the docs' table is what the checks gave."""

import re
import shutil
import subprocess

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.util import read_csv, read_ref_opt_file

from conftest import cli, cli_env, fmu_path
from smcstudy.core import cosim
from smcstudy.crosscheck import checks, tree
from smcstudy.reports import readme, stamp

MODELS = {"cs": ["SphericalMotor"] + list(cosim.CONTROLLERS) + ["Actuator", "Sensor"], "me": ["SphericalMotor"]}
FILES = ("{m}.fmu", "{m}_in.csv", "{m}_ref.csv", "{m}_ref.opt", "ReadMe.md")
STEPPED = {"SphericalMotor", "Actuator"}  # torques held over each step
SIGN_LAWS = ["SMC", "PDParallelSMC", "FuzzySMC", "SuperTwistingSMC"]


@pytest.fixture(scope="module")
def submission(tmp_path_factory):
    root = tmp_path_factory.mktemp("cross-check")
    r = subprocess.run(cli("cross-check", "--out", str(root)), capture_output=True, text=True, env=cli_env(),
                       timeout=900)
    assert r.returncode == 0, r.stderr
    return root


@pytest.fixture(scope="module")
def checked(submission):
    return checks.run_all(submission, say=lambda s: None)


def every_folder():
    return [(k, p, m) for k, models in MODELS.items() for p in tree.PLATFORMS for m in models]


def test_every_model_and_interface_has_its_folder_with_the_rules_files(submission):
    found = {(k, p, m): d for k, p, m, d in checks.folders(submission)}
    assert sorted(found) == sorted(every_folder())
    for (_, _, m), d in found.items():
        assert sorted(f.name for f in d.iterdir()) == sorted(f.format(m=m) for f in FILES)
        assert (d / f"{m}.fmu").read_bytes() == fmu_path(m).read_bytes()
        assert all(f.stat().st_size <= 1e6 for f in d.iterdir() if f.suffix != ".fmu")


@pytest.mark.parametrize("kind,model", [(k, m) for k, ms in MODELS.items() for m in ms])
def test_the_csvs_follow_appendix_b(submission, kind, model):
    d = tree.folder(submission, kind, "linux64", model)
    md = read_model_description(str(d / f"{model}.fmu"))
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    number = re.compile(r"^-?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?$")
    for suffix, names in (("_in.csv", inputs), ("_ref.csv", None)):
        lines = (d / f"{model}{suffix}").read_text().splitlines()
        header = lines[0].split(",")
        assert all(h.startswith('"') and h.endswith('"') for h in header) and header[0] == '"time"'
        got = [h.strip('"') for h in header[1:]]
        assert got == names if names else 1 <= len(got) <= 10  # every input; at most 10 reference variables
        cells = [ln.split(",") for ln in lines[1:]]
        assert all(len(c) == len(header) and all(number.match(x) for x in c) for c in cells)
        t = np.array([float(c[0]) for c in cells])
        assert (np.diff(t) >= 0).all()
        repeats = np.unique(t, return_counts=True)[1]
        stepped = suffix == "_in.csv" and model in STEPPED
        assert repeats.max() == (2 if stepped else 1)  # a step is two rows at one time, never more
    opt = read_ref_opt_file(str(d / f"{model}_ref.opt"))
    assert set(opt) == {"StartTime", "StopTime", "StepSize", "RelTol", "OutputIntervalLength"}


def test_the_validator_finds_no_problems(checked):
    fmus, results, problems, lines = checked[1]
    assert problems == 0, lines
    assert fmus == len(every_folder())
    assert results == 3 * sum(map(len, MODELS.values()))  # the C importer's linux64 and win64, fmpy's linux64


def test_fmpy_cross_check_passes_every_linux64_folder(checked):
    assert {(r["type"], r["model"]): r["fmpy"] for r in checked[0]} == {
        (k, m): "passed" for k, ms in MODELS.items() for m in ms}


def test_the_c_importer_passes_every_folder_on_linux64_and_win64(checked):
    for platform in ("linux64", "win64"):
        assert {(r["type"], r["model"]): r[platform] for r in checked[0]} == {
            (k, m): "passed" for k, ms in MODELS.items() for m in ms}, platform


@pytest.mark.parametrize("platform", ["linux64", "win64"])
def test_the_references_agree_with_the_fmus_to_rounding(submission, checked, platform):
    """The independent references against the FMUs run by the C importer: far inside the band."""
    for kind, ms in MODELS.items():
        for m in ms:
            ref = read_csv(str(tree.folder(submission, kind, platform, m) / f"{m}_ref.csv"))
            res_dir = checks.result_folder(submission, kind, platform, checks.IMPORTER, tree.version(), m)
            out = read_csv(str(res_dir / f"{m}_out.csv"))
            assert np.allclose(ref["time"], out["time"], rtol=0, atol=1e-12), (kind, m)
            for n in ref.dtype.names[1:]:
                scale = max(1.0, np.abs(ref[n]).max())
                assert np.abs(ref[n] - out[n]).max() <= 1e-10 * scale, (kind, m, n)


def test_a_corrupted_reference_fails_in_the_c_importer(submission, checked, tmp_path):
    src = tree.folder(submission, "cs", "linux64", "SMC")
    bad = tmp_path / "fmus" / "2.0" / "cs" / "linux64" / "smc-fmu" / "0" / "SMC"
    shutil.copytree(src, bad)
    lines = (bad / "SMC_ref.csv").read_text().splitlines()
    half = len(lines) // 2
    lines[half:] = [re.sub(r"^([^,]*),[^,]*,", r"\1,5.0,", ln) for ln in lines[half:]]  # tau[1] = 5 N.m
    (bad / "SMC_ref.csv").write_text("\n".join(lines) + "\n")
    res = tmp_path / "result"
    res.mkdir()
    unpacked = checks.WORK / "fmus" / "cs" / "linux64" / "SMC"
    r = subprocess.run([str(checks.build("linux64")), str(unpacked), str(bad), str(res)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 1 and (res / "failed").exists() and not (res / "passed").exists()
    assert "tau[1] outside the band" in (res / "README.md").read_text()


@pytest.mark.parametrize("law", list(cosim.CONTROLLERS))
def test_a_controller_result_does_not_depend_on_how_its_inputs_are_interpolated(submission, law):
    """The same run with the inputs held from row to row (every row repeated as a step at the
    next one) as with fmpy's linear interpolation: identical outputs."""
    d = tree.folder(submission, "cs", "linux64", law)
    linear = read_csv(str(d / f"{law}_in.csv"))
    pairs = np.repeat(np.arange(len(linear)), 2)  # rows (t_0, u_0), (t_1, u_0), (t_1, u_1), (t_2, u_1) ..
    held = linear[pairs[:-1]].copy()
    held["time"] = linear["time"][pairs[1:]]
    runs = [fmpy.simulate_fmu(str(d / f"{law}.fmu"), stop_time=tree_stop(d, law), input=u, output=["tau[1]",
                              "tau[2]", "tau[3]"]) for u in (linear, held)]
    assert len(runs[0]) == len(runs[1]) == len(linear)
    for n in ("tau[1]", "tau[2]", "tau[3]"):
        assert np.array_equal(runs[0][n], runs[1][n]), n


def tree_stop(d, model):
    return read_ref_opt_file(str(d / f"{model}_ref.opt"))["StopTime"]


def test_no_input_is_near_a_switching_decision(submission):
    """The ReadMes' margins: |S| far above the rounding of its terms, the encoder's angles
    away from a rounding boundary."""
    for law in SIGN_LAWS:
        text = (tree.folder(submission, "cs", "linux64", law) / "ReadMe.md").read_text()
        ratio = float(re.search(r"rad/s, ([\d.e+]+) times the rounding", text).group(1))
        assert ratio > 1e6, law
    text = (tree.folder(submission, "cs", "linux64", "Sensor") / "ReadMe.md").read_text()
    assert float(re.search(r"rounding boundary: ([\d.e-]+) rad", text).group(1)) > 1e-12


def test_the_tree_repeats_byte_for_byte(submission, tmp_path):
    again = tree.write(tmp_path, say=lambda s: None)
    a = sorted(p.relative_to(submission) for p in (submission / "fmus").rglob("*") if p.is_file())
    b = sorted(p.relative_to(again) for p in (again / "fmus").rglob("*") if p.is_file())
    assert a == b
    assert all((submission / p).read_bytes() == (again / p).read_bytes() for p in a)


def test_the_table_of_the_docs_is_what_the_checks_gave(checked):
    assert readme.block("cross-check") == stamp.stamped(checks.table(*checked)).strip(), (
        "docs/conformance.md's cross-check table is not what the checks give now: "
        "python -m smcstudy cross-check --check")


@pytest.mark.parametrize("args,message", [
    (["--out", "README.md"], "is not a folder"),
    (["--bogus"], "unrecognized arguments"),
])
def test_the_command_refuses_bad_options_in_one_line(args, message):
    r = subprocess.run(cli("cross-check", *args), capture_output=True, text=True, env=cli_env(), timeout=60,
                       cwd=cosim.ROOT)
    assert r.returncode == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
