"""Every bad input raises the right exception with the command line's one-line message."""

import numpy as np
import pytest

import sightline
from conftest import run_cli


def cli_message(cli, *args):
    code, _, last = run_cli(cli, "plan", *args, "-q")
    assert code != 0
    prefix = "sightline: error: "
    assert last.startswith(prefix), last
    return last[len(prefix):]


def test_missing_file(cli, tmp_path):
    missing = str(tmp_path / "missing.ply")
    with pytest.raises(FileNotFoundError) as e:
        sightline.prepare(missing)
    assert str(e.value) == cli_message(cli, missing)
    with pytest.raises(FileNotFoundError):
        sightline.read_mesh(missing)


def test_corrupt_file(cli, tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_text("not a mesh\n")
    with pytest.raises(RuntimeError) as e:
        sightline.prepare(str(bad))
    assert str(e.value) == cli_message(cli, str(bad))


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--delta", "-1mm"], {"delta": "-1mm"}),
        (["--delta", "0.01mm"], {"delta": "0.01mm"}),
        (["--delta", "abc"], {"delta": "abc"}),
        (["--theta-max", "95deg"], {"theta_max": "95deg"}),
        (["--sensor", "nope"], {"sensor": "nope"}),
    ],
)
def test_bad_part_settings(cli, cup_ply, cli_args, kwargs):
    with pytest.raises(ValueError) as e:
        sightline.prepare(cup_ply, **kwargs)
    assert str(e.value) == cli_message(cli, cup_ply, *cli_args)


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--refine-tilt", "100deg"], {"refine_tilt": "100deg"}),
        (["--scp-time", "-1s"], {"scp_time": "-1s"}),
        (["--depth-shift", "-5mm"], {"depth_shift": "-5mm"}),
        (["--delta-beta", "120deg"], {"delta_beta": "120deg"}),
        (["--path-time", "0s"], {"path_time": 0}),
        (["--coverage", "0", "--cell", "abb-dual", "-o", "x.json"], {"coverage": 0, "cell": "abb-dual"}),
        (["--certify", "--cell", "abb-dual", "-o", "x.json"], {"certify": True, "cell": "abb-dual"}),
        (["--scp-time", "10parsecs"], {"scp_time": "10parsecs"}),
    ],
)
def test_bad_plan_settings(cli, cup_ply, small_part, cli_args, kwargs):
    with pytest.raises(ValueError) as e:
        sightline.plan(small_part, **kwargs)
    assert str(e.value) == cli_message(cli, cup_ply, "--delta", "3mm", *cli_args)


def test_unknown_cell(cli, cup_ply, small_part, tmp_path):
    with pytest.raises(ValueError) as e:
        sightline.plan(small_part, cell="nope")
    out = str(tmp_path / "x.json")
    assert str(e.value) == cli_message(cli, cup_ply, "--delta", "3mm", "--cell", "nope", "-o", out)


def test_part_below_the_spacing(cli, cup_ply):
    # A part smaller than delta_max is refused while it is prepared, as the command line does.
    with pytest.raises(RuntimeError) as e:
        sightline.prepare(cup_ply, delta="3mm", fit="2mm")
    assert "below --delta" in str(e.value)
    assert str(e.value) == cli_message(cli, cup_ply, "--delta", "3mm", "--fit", "2mm")


def test_bad_arrays_and_types(small_part):
    with pytest.raises(ValueError, match="face 0 has index 5"):
        sightline.prepare(sightline.Mesh(np.zeros((3, 3)), [[0, 1, 5]]))
    with pytest.raises(ValueError, match="vertices must be"):
        sightline.Mesh(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(ValueError, match="triangles must be"):
        sightline.Mesh(np.zeros((3, 3)), [[0.0, 1.0, 2.0]])
    with pytest.raises(ValueError, match="non-finite"):
        sightline.Mesh(np.full((3, 3), np.nan), [[0, 1, 2]])
    with pytest.raises(ValueError, match="quaternion"):
        small_part.simulate([[0, 0, 1]], [[0, 0, 0, 0]])
    with pytest.raises(ValueError, match="unknown method"):
        sightline.plan(small_part, method="nope")
    with pytest.raises(ValueError, match="--scp-rounds must be"):
        sightline.plan(small_part, scp_rounds=-1)
    with pytest.raises(ValueError, match="--refine must be an integer"):
        sightline.plan(small_part, refine=2.5)
    with pytest.raises(TypeError):
        sightline.plan("cup.ply")


def test_output_folder_checked_before_work(small_part, tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        sightline.plan(small_part, output=str(tmp_path / "no" / "plan.json"))
