"""The Python plan equals the command line's plan for the same seed and options."""

import json
import os
import subprocess
import threading

import numpy as np
import pytest

import sightline

RUN_DEPENDENT = ("timings", "search_seconds", "planning_seconds", "sampling_seconds",
                 "bound_seconds", "threads", "programs")


def strip_run_dependent(j):
    """Mirrors tests/cli/test_cli.cpp: drops wall-clock keys, threads and program paths."""
    if isinstance(j, dict):
        return {k: strip_run_dependent(v) for k, v in j.items() if k not in RUN_DEPENDENT}
    if isinstance(j, list):
        return [strip_run_dependent(v) for v in j]
    return j


def cli_plan(cli, mesh, out, *args):
    subprocess.run([cli, "plan", mesh, "-q", "-o", out, *args], check=True, capture_output=True)
    with open(out) as f:
        return json.load(f)


def test_same_plan_as_cli(cli, cup_ply, tmp_path):
    cli_doc = cli_plan(cli, cup_ply, str(tmp_path / "cli.json"), "--delta", "3mm", "--seed", "7",
                       "--refine", "6", "--refine-tilt", "10deg", "--coverage", "0.85",
                       "--threads", "2")
    part = sightline.prepare(cup_ply, delta="3mm", seed=7)
    messages, callers = [], set()

    def progress(message):
        messages.append(message)
        callers.add(threading.get_ident())

    plan = sightline.plan(part, seed=7, refine=6, refine_tilt="10deg", coverage=0.85,
                          threads=1, progress=progress)
    assert any(m.startswith("planning with sparse") for m in messages)
    assert any(m.startswith("set cover:") for m in messages)
    assert callers == {threading.get_ident()}  # delivered on the calling thread
    out = tmp_path / "py.json"
    assert plan.save(str(out)) == []
    with open(out) as f:
        py_doc = json.load(f)
    assert strip_run_dependent(py_doc) == strip_run_dependent(cli_doc)
    assert strip_run_dependent(json.loads(plan.document())) == strip_run_dependent(cli_doc)

    # the Plan's arrays are the document's figures
    vps = cli_doc["viewpoints"]
    np.testing.assert_array_equal(plan.positions, [v["position"] for v in vps])
    np.testing.assert_array_equal(plan.quaternions, [v["orientation"] for v in vps])
    np.testing.assert_array_equal(plan.visible_counts, [v["visible"] for v in vps])
    assert plan.selected == [v["viewpoint"] for v in cli_doc["selected"]["views"]]
    assert plan.selected == cli_doc["tour"]["order"]
    assert plan.tour_seconds == cli_doc["tour"]["seconds"]
    assert plan.coverage_curve == cli_doc["evaluation"]["coverage_curve"]
    assert (plan.auc, plan.c2, plan.c4, plan.c6) == tuple(
        cli_doc["evaluation"][k] for k in ("auc", "c2", "c4", "c6"))
    assert plan.cover["count"] == len(plan.selected)
    assert plan.cell is None and plan.cycle_time is None and not plan.has_cell


def test_plan_output_written_like_cli(small_part, tmp_path):
    out = tmp_path / "plan.json"
    plan = sightline.plan(small_part, refine=0, output=out)
    doc = json.loads(out.read_text())
    assert doc["format"] == "sightline-plan" and doc["input"]["mesh"] == "cup"
    assert strip_run_dependent(doc) == strip_run_dependent(json.loads(plan.document()))


def test_baseline_and_no_selection(small_part):
    plan = sightline.plan(small_part, method="offset-dof", coverage=0, eval_views=5)
    assert len(plan.coverage_curve) == 5 and plan.selected == [] and plan.cover is None
    assert plan.tour_seconds is None


def test_same_cell_plan_as_cli(cli, cup_ply, tmp_path):
    cli_dir = tmp_path / "cli"
    py_dir = tmp_path / "py"
    cli_dir.mkdir()
    py_dir.mkdir()
    cli_doc = cli_plan(cli, cup_ply, str(cli_dir / "plan.json"), "--delta", "3mm", "--cell",
                       "abb-dual", "--refine", "0")
    part = sightline.prepare(cup_ply, delta="3mm")
    plan = sightline.plan(part, cell="abb-dual", refine=0)
    files = plan.save(str(py_dir / "plan.json"))
    py_doc = json.loads((py_dir / "plan.json").read_text())
    assert strip_run_dependent(py_doc) == strip_run_dependent(cli_doc)
    assert plan.has_cell and plan.cycle_time == cli_doc["cell"]["cycle_time"]["total_seconds"]
    assert plan.selected == [v["viewpoint"] for v in cli_doc["cell"]["selected"]["views"]]
    assert plan.configurations == [v["configuration"] for v in cli_doc["cell"]["selected"]["views"]]
    assert plan.paths == [l["waypoints"] for l in cli_doc["cell"]["paths"]["legs"]]
    assert sorted(os.path.basename(f) for f in files) == sorted(
        os.path.basename(f) for f in cli_doc["cell"]["programs"])
    for f in files:  # the programs are the same files
        assert (py_dir / os.path.basename(f)).read_text() == (cli_dir / os.path.basename(f)).read_text()
    again = plan.write_programs(str(tmp_path), stem="again")
    assert any(f.endswith("again_trajectory.csv") for f in again)
