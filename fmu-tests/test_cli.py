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
