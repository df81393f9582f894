"""The viewer and the picture from Python: the same files `sightline view` / `render` write."""

import os
import struct
import subprocess
import zlib

import pytest

import sightline


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_view_and_render_of_a_saved_plan(tmp_path):
    mesh = tmp_path / "cup.ply"
    subprocess.run([os.environ["SIGHTLINE_CLI"], "example", "--shape", "cup", "-o", str(mesh)],
                   check=True, capture_output=True)
    part = sightline.prepare(mesh, delta="3mm", seed=2)
    plan = sightline.plan(part, seed=2, refine=3)
    plan.save(str(tmp_path / "plan.json"))
    figures = sightline.view(tmp_path / "plan.json", tmp_path / "plan.html")
    html = (tmp_path / "plan.html").read_text()
    assert "<html" in html.lower() and "THREE" in html
    # The recomputed coverage of the selected views is the plan's own.
    assert figures["coverage"] == pytest.approx(plan.cover["coverage"], abs=1e-12)
    assert 0 <= figures["never_measurable_fraction"] < 1
    # The CLI writes the same page for the same plan.
    subprocess.run([os.environ["SIGHTLINE_CLI"], "view", str(tmp_path / "plan.json"), "-o",
                    str(tmp_path / "cli.html"), "-q"], check=True, capture_output=True)
    assert (tmp_path / "cli.html").read_text() == html
    sightline.render(tmp_path / "plan.json", tmp_path / "plan.png", size=(320, 240))
    assert png_size(tmp_path / "plan.png") == (320, 240)
    # Bad input: the library's one-line message, nothing written.
    with pytest.raises(ValueError):
        sightline.render(tmp_path / "plan.json", tmp_path / "bad.png", size=(0, 240))
    assert not (tmp_path / "bad.png").exists()
    (tmp_path / "foreign.json").write_text('{"hello": 1}')
    with pytest.raises((ValueError, RuntimeError)) as e:
        sightline.view(tmp_path / "foreign.json", tmp_path / "x.html")
    assert "foreign.json" in str(e.value)
    assert not (tmp_path / "x.html").exists()
