"""Shared fixtures: the CLI (SIGHTLINE_CLI, set by CMake), a cup written by it, small parts."""

import os
import subprocess

import pytest

import sightline


def cli_path():
    path = os.environ.get("SIGHTLINE_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("SIGHTLINE_CLI is not set (run through ctest)")
    return path


@pytest.fixture(scope="session")
def cli():
    return cli_path()


def cli_example(tmp_path_factory, cli, shape, name):
    """Writes the CLI's example `shape` (`sightline example`) to a new folder; returns the path."""
    path = tmp_path_factory.mktemp("parts") / name
    subprocess.run([cli, "example", "--shape", shape, "-o", str(path)], check=True,
                   capture_output=True)
    return str(path)


@pytest.fixture(scope="session")
def cup_ply(tmp_path_factory, cli):
    """The CLI's example cup (millimetres), written by `sightline example`."""
    return cli_example(tmp_path_factory, cli, "cup", "cup.ply")


@pytest.fixture(scope="session")
def bored_step(tmp_path_factory, cli):
    """The CLI's example bored box as STEP (160 x 120 x 80 mm, a 50 mm bore along z)."""
    return cli_example(tmp_path_factory, cli, "bored-box", "bored.step")


@pytest.fixture(scope="session")
def small_part():
    """The cup at delta 3 mm (about 7 k points), built from the generated mesh."""
    return sightline.prepare(sightline.example_mesh("cup"), delta="3mm")


def run_cli(cli, *args):
    """Runs the CLI; returns (exit code, stdout, the last stderr line)."""
    r = subprocess.run([cli, *args], capture_output=True, text=True)
    lines = [l for l in r.stderr.splitlines() if l.strip()]
    return r.returncode, r.stdout, lines[-1] if lines else ""
