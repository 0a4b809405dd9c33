"""Every command of `python -m smcstudy` refuses bad options in one line on stderr (exit 2),
before it runs or writes anything, and in bounded time."""

import subprocess

import pytest

from smcstudy.__main__ import COMMANDS
from smcstudy.core import cosim
from conftest import cli, cli_env


def refused(*args):
    r = subprocess.run(cli(*args), capture_output=True, text=True, env=cli_env(), timeout=60, cwd=cosim.ROOT)
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
    return r.stderr


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_an_unknown_option_is_one_line(command):
    assert "error:" in refused(command, "--bogus")


def test_an_unknown_command_is_one_line():
    assert "unknown command 'bogus'" in refused("bogus")


@pytest.mark.parametrize("args,message", [
    (["libcosim-osp", "NoSuchLaw", "nominal"], "invalid choice: 'NoSuchLaw'"),
    (["ecos-ssp", "SMC", "nowhere"], "invalid choice: 'nowhere'"),
    (["libcosim-osp", "SMC", "nominal", "--stop", "-1"], "--stop must be in"),  # it used to run without end
    (["libcosim-ssp", "SMC", "nominal", "--stop", "0.0015"], "whole number of 0.001 s steps"),
    (["libcosim-ssp", "SMC", "nominal", "--stop", "1e9"], "--stop must be in"),
    (["ecos-ssp", "SMC", "nominal", "--log-level", "loud"], "invalid choice: 'loud'"),
])
def test_the_engines_command_checks_its_arguments(args, message):
    assert message in refused("engines", *args)


def test_a_run_of_no_steps_is_refused_by_the_library_too():
    from smcstudy.engines import engines
    with pytest.raises(ValueError, match="at least one step"):
        engines.run("libcosim-osp", "SMC", stop=-1.0)


def helped(args, env):
    r = subprocess.run(cli(*args), capture_output=True, text=True, env=env, timeout=120, cwd=cosim.ROOT)
    assert r.returncode == 0 and r.stderr == "", (args, r.stderr[-2000:])
    return r.stdout


@pytest.fixture(scope="module")
def unpackaged(tmp_path_factory):
    """A checkout where nothing has been packaged yet: the sources the package reads, no target/."""
    root = tmp_path_factory.mktemp("unpackaged")
    for name in ("modelDescription", "Cargo.toml", "README.md", "docs", "results", "fmu-tests"):
        (root / name).symlink_to(cosim.ROOT / name)
    return {**cli_env(), "SMCSTUDY_ROOT": str(root)}


@pytest.mark.parametrize("packaged", [True, False], ids=["packaged", "before-packaging"])
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_commands_help_is_its_own_before_and_after_packaging(command, packaged, unpackaged):
    """`study --help` printed the sweep's usage, and `study` and `parasitic` crashed on a
    missing FMU before anything was packaged."""
    out = helped([command, "--help"], cli_env() if packaged else unpackaged)
    assert out.startswith(f"usage: python -m smcstudy {command}"), out[:200]


def test_the_console_script_and_the_version():
    """`pip install ./scripts` gives the `smcstudy` command; its version is the crate's."""
    import pathlib
    import sys
    import smcstudy
    script = pathlib.Path(sys.executable).parent / "smcstudy"
    assert script.is_file(), "scripts/venv.sh installs the package (pip install -e ./scripts)"
    r = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "study" in r.stdout
    assert smcstudy.__version__ == smcstudy.crate_version()
