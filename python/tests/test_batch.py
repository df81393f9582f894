"""sightline batch: a catalogue of generated parts planned on a local Dask cluster of 2 workers.

Oracles: every batch plan equals the single-part `sightline plan` of the same mesh, options and
seed (the documents minus wall-clock keys); a bad part's error is the one `sightline plan` prints
for it; after a worker is killed with SIGKILL mid-task and after Ctrl-C, every part is planned
exactly once and equals its single-part plan; a rerun skips exactly the unchanged parts.
"""

import json
import os
import signal
import subprocess
import sys
import time

import distributed  # noqa: F401 (python3-distributed, scripts/packages.txt: missing = failure)
import pytest

import sightline
from sightline import batch
from conftest import run_cli
from test_plan import strip_run_dependent


# The searches' wall-clock safety caps raised far above what these parts need, so that no cap
# binds on a loaded machine and every plan is the same on any machine (plan.json "reproducible").
CAPS = {"scp_time": "120s", "tour_time": "120s"}
# Cups, spheres and boxes of several sizes; small samplings keep each plan well under a second.
FAST_PARTS = [
    ("cup-80", "cup", {"delta": "3mm", "fit": "80mm", "seed": 3, "refine": 2}),
    ("cup-140", "cup", {"delta": "3mm", "fit": "140mm", "seed": 4, "coverage": 0.85}),
    ("sphere-100", "sphere", {"delta": "3mm", "fit": "100mm", "seed": 5, "refine": 0}),
    ("sphere-160", "sphere", {"delta": "4mm", "fit": "160mm", "seed": 6, "refine": 2}),
    ("box-120", "cavity-box", {"delta": "3mm", "fit": "120mm", "seed": 7, "refine": 2}),
    ("box-200", "cavity-box", {"delta": "4mm", "fit": "200mm", "seed": 8, "refine": 0}),
]
FAST_PARTS = [(n, s, dict(o, **CAPS)) for n, s, o in FAST_PARTS]
# Parts of one to a few seconds each, so that a worker can be killed (or the batch interrupted)
# while it plans.
SLOW_PARTS = [(f"cup-slow-{i}", "cup",
               dict({"delta": "1.5mm", "fit": f"{110 + 10 * i}mm", "seed": i}, **CAPS))
              for i in range(6)]


def write_meshes(folder):
    folder.mkdir(exist_ok=True)
    for shape in ("cup", "sphere", "cavity-box"):
        sightline.example_mesh(shape).save(str(folder / f"{shape}.ply"))


def write_csv(path, parts, extra_rows=()):
    keys = sorted({k for _, _, o in parts for k in o})
    lines = ["# generated parts", ",".join(["name", "mesh"] + keys)]
    for name, shape, opts in parts:
        lines.append(",".join([name, f"meshes/{shape}.ply"] + [str(opts.get(k, "")) for k in keys]))
    lines += [",".join(r + [""] * len(keys)) for r in extra_rows]
    path.write_text("\n".join(lines) + "\n")


def cli_args(opts):
    args = []
    for k, v in opts.items():
        args += ["--" + k.replace("_", "-"), str(v)]
    return args


def single_part_plan(cli, mesh, opts, out):
    """The oracle: `sightline plan` of one part (two library threads; the batch plans with one)."""
    subprocess.run([cli, "plan", mesh, "-q", "-o", str(out), "--threads", "2", *cli_args(opts)],
                   check=True, capture_output=True)
    doc = json.loads(out.read_text())
    assert doc["reproducible"]["deterministic"]  # no safety cap bound: any machine, same plan
    return strip_run_dependent(doc)


def read_results(out):
    doc = json.loads((out / "results.json").read_text())
    return {r["part"]: r for r in doc["parts"]}


def plan_doc(out, name):
    return strip_run_dependent(json.loads((out / "parts" / name / "plan.json").read_text()))


def leftovers(out):
    """Temporary files or folders moved aside: what an interrupted write would leave."""
    found = []
    for root, dirs, files in os.walk(out):
        for f in dirs + files:
            if ".tmp" in f or ".old-" in f:
                found.append(os.path.join(root, f))
    return found


def batch_cli(cli, *args, **kw):
    return subprocess.run([cli, "batch", *args], capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def fast(tmp_path_factory, cli):
    """The fast catalogue with two bad parts, planned once by `sightline batch --workers 2`, and
    the single-part plans of its good parts."""
    root = tmp_path_factory.mktemp("batch")
    write_meshes(root / "meshes")
    (root / "meshes" / "corrupt.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\n")
    catalogue = root / "catalogue.csv"
    write_csv(catalogue, FAST_PARTS, [["missing", "meshes/nothing.ply"],
                                      ["corrupt", "meshes/corrupt.ply"]])
    out = root / "out"
    run = batch_cli(cli, str(catalogue), "-o", str(out), "--workers", "2", "--json")
    refs = {}
    for name, shape, opts in FAST_PARTS:
        refs[name] = single_part_plan(cli, str(root / "meshes" / f"{shape}.ply"), opts,
                                      root / f"ref-{name}.json")
    return {"root": root, "catalogue": catalogue, "out": out, "run": run, "refs": refs}


def test_batch_plans_equal_single_part_plans(fast, cli):
    run, out = fast["run"], fast["out"]
    assert run.returncode == batch.EXIT_PARTS_FAILED, run.stderr
    summary = json.loads(run.stdout)
    assert summary["counts"] == {"planned": len(FAST_PARTS), "failed": 2}
    rows = read_results(out)
    assert list(rows) == [p[0] for p in FAST_PARTS] + ["missing", "corrupt"]  # catalogue order
    for name, _, _ in FAST_PARTS:
        doc = plan_doc(out, name)
        assert doc == fast["refs"][name], name
        selected = doc["selected"]
        row = rows[name]
        assert row["status"] == "planned" and row["error"] is None
        assert row["views"] == len(selected["views"]) == selected["count"]
        assert row["coverage"] == selected["coverage"]
        assert row["tour_seconds"] == doc["tour"]["seconds"]
        assert row["seconds"] > 0 and row["plan"] == f"parts/{name}/plan.json"
        assert (out / "parts" / name / batch.PART_MANIFEST).is_file()
    assert leftovers(out) == []
    # the CSV table says the same as the JSON one
    csv_lines = (out / "results.csv").read_text().splitlines()
    assert csv_lines[0].split(",")[:8] == list(batch.RESULT_COLUMNS)[:8]
    assert len(csv_lines) == 1 + len(rows)
    assert "sightline batch: 8 parts: 6 planned" in run.stderr


def test_bad_parts_reported_with_the_cli_message(fast, cli):
    rows = read_results(fast["out"])
    for name in ("missing", "corrupt"):
        mesh = str(fast["root"] / "meshes" / f"{'nothing' if name == 'missing' else name}.ply")
        code, _, last = run_cli(cli, "plan", mesh, "-q")
        assert code != 0 and last.startswith("sightline: error: ")
        assert rows[name]["status"] == "failed"
        assert rows[name]["error"] == last[len("sightline: error: "):]
        assert not (fast["out"] / "parts" / name).exists()
        assert f"{name} failed: " in fast["run"].stderr


def test_rerun_skips_everything_and_a_touched_part_is_replanned(fast, cli):
    out, catalogue = fast["out"], fast["catalogue"]
    stamps = {n: (out / "parts" / n / "plan.json").stat().st_mtime_ns for n, _, _ in FAST_PARTS}
    # The mesh file touched (new mtime, same bytes) is no change: inputs are content hashes.
    os.utime(fast["root"] / "meshes" / "sphere.ply")
    summary = batch.run_batch(str(catalogue), str(out), workers=2, progress=None)
    assert summary["counts"] == {"skipped": len(FAST_PARTS), "failed": 2}
    for name, _, _ in FAST_PARTS:
        assert (out / "parts" / name / "plan.json").stat().st_mtime_ns == stamps[name]
        assert plan_doc(out, name) == fast["refs"][name]

    # One part's options change: only it is replanned, and equals its new single-part plan.
    parts = [(n, s, dict(o, coverage=0.8) if n == "box-120" else o) for n, s, o in FAST_PARTS]
    write_csv(catalogue, parts)
    summary = batch.run_batch(str(catalogue), str(out), workers=2, progress=None)
    status = {r["part"]: r["status"] for r in summary["parts"]}
    assert status == {n: "planned" if n == "box-120" else "skipped" for n, _, _ in FAST_PARTS}
    ref = single_part_plan(cli, str(fast["root"] / "meshes" / "cavity-box.ply"), parts[4][2],
                           fast["root"] / "ref-box-120-b.json")
    assert plan_doc(out, "box-120") == ref and ref != fast["refs"]["box-120"]
    for name, _, _ in FAST_PARTS:
        if name != "box-120":
            assert (out / "parts" / name / "plan.json").stat().st_mtime_ns == stamps[name]

    # A mesh's content changes: the parts made from it are replanned, the others skipped.
    cup = fast["root"] / "meshes" / "cup.ply"
    sightline.Mesh(sightline.example_mesh("cup").vertices * 1.01,
                   sightline.example_mesh("cup").triangles).save(str(cup))
    summary = batch.run_batch(str(catalogue), str(out), workers=2, progress=None)
    status = {r["part"]: r["status"] for r in summary["parts"]}
    assert status == {n: "planned" if s == "cup" else "skipped" for n, s, _ in parts}
    assert leftovers(out) == []


@pytest.fixture(scope="module")
def slow(tmp_path_factory):
    """The slow catalogue and its single-part plans (in this process, through the module: the
    Python plan equals the CLI's, test_plan.py)."""
    root = tmp_path_factory.mktemp("slow")
    write_meshes(root / "meshes")
    catalogue = root / "catalogue.csv"
    write_csv(catalogue, SLOW_PARTS)
    refs = {}
    for name, shape, opts in SLOW_PARTS:
        prep = {k: v for k, v in opts.items() if k in ("delta", "fit", "seed")}
        part = sightline.prepare(str(root / "meshes" / f"{shape}.ply"), **prep)
        plan_kw = {k: v for k, v in opts.items() if k not in ("delta", "fit")}
        doc = json.loads(sightline.plan(part, **plan_kw).document())
        assert doc["reproducible"]["deterministic"]
        refs[name] = strip_run_dependent(doc)
    return {"root": root, "catalogue": catalogue, "refs": refs}


def wait_for(condition, timeout, what):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def finished(out):
    try:
        return [r for r in read_results(out).values() if r["status"] != "pending"]
    except (OSError, ValueError):
        return []


def test_killed_worker_costs_only_its_task(slow, tmp_path):
    """On a running scheduler (--scheduler) with 2 workers; one is killed with SIGKILL while it
    plans a part: that part is planned again elsewhere and every part is planned exactly once."""
    from distributed import Client, LocalCluster

    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=50) as cluster, Client(cluster) as client:
        proc = subprocess.Popen([sys.executable, "-m", "sightline.batch", str(slow["catalogue"]),
                                 "-o", str(out), "--scheduler", cluster.scheduler_address],
                                stderr=subprocess.PIPE, text=True)
        try:
            # mid-batch: a part is done, and a worker is planning another one
            wait_for(lambda: finished(out), 120, "a first part")

            def busy():
                for worker, keys in client.processing().items():
                    for key in keys:
                        name = key.split("-", 1)[1].rsplit("-", 1)[0]
                        if not (out / "parts" / name / batch.PART_MANIFEST).exists():
                            return worker, name
                return None

            victim, name = wait_for(busy, 60, "a worker planning a part")
            pid = client.run(os.getpid, workers=[victim])[victim]
            os.kill(pid, signal.SIGKILL)
            _, stderr = proc.communicate(timeout=180)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert proc.returncode == 0, stderr
    rows = read_results(out)
    assert sorted(rows) == sorted(n for n, _, _ in SLOW_PARTS)
    assert all(r["status"] == "planned" for r in rows.values()), rows
    assert rows[name]["worker"] != victim  # retried on another (or the restarted) worker
    assert stderr.count(" planned: ") == len(SLOW_PARTS)  # each part reported once
    for n, _, _ in SLOW_PARTS:
        assert plan_doc(out, n) == slow["refs"][n], n
    assert leftovers(out) == []


def test_interrupt_stops_cleanly_and_rerun_resumes(slow, tmp_path, cli):
    out = tmp_path / "out"
    proc = subprocess.Popen([cli, "batch", str(slow["catalogue"]), "-o", str(out), "--workers",
                             "2"], stderr=subprocess.PIPE, text=True)
    try:
        wait_for(lambda: finished(out), 120, "a first part")
        proc.send_signal(signal.SIGINT)
        t0 = time.monotonic()
        _, stderr = proc.communicate(timeout=60)
        stop_seconds = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == batch.EXIT_INTERRUPTED, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    assert stop_seconds < 20
    rows = read_results(out)
    done = {n for n, r in rows.items() if r["status"] == "planned"}
    assert done and len(done) < len(SLOW_PARTS)
    assert {r["status"] for n, r in rows.items() if n not in done} == {"pending"}
    for n in done:
        assert plan_doc(out, n) == slow["refs"][n]
    # The rerun skips what was done (and a part a worker completed while the cluster closed),
    # and plans the rest.
    run = batch_cli(cli, str(slow["catalogue"]), "-o", str(out), "--workers", "2", "--json")
    assert run.returncode == 0, run.stderr
    status = {r["part"]: r["status"] for r in json.loads(run.stdout)["parts"]}
    skipped = {n for n, s in status.items() if s == "skipped"}
    assert done <= skipped and len(skipped) < len(SLOW_PARTS)
    assert {n for n, s in status.items() if s == "planned"} == {n for n, _, _ in SLOW_PARTS} - skipped
    for n, _, _ in SLOW_PARTS:
        assert plan_doc(out, n) == slow["refs"][n], n
    assert leftovers(out) == []


def test_catalogue_formats_and_errors(tmp_path, cli):
    write_meshes(tmp_path / "meshes")
    folder = tmp_path / "meshes"
    (folder / "cup.yaml").write_text("delta: 2mm\nrefine: 3\ntheta-max: 60\n")
    parts = batch.load_catalogue(str(folder))
    assert [p["name"] for p in parts] == ["cavity-box", "cup", "sphere"]
    assert parts[1]["options"] == {"delta": "2mm", "refine": 3, "theta_max": "60"}
    assert parts[0]["options"] == {} and parts[0]["mesh"] == str(folder / "cavity-box.ply")

    yml = tmp_path / "cat.yaml"
    yml.write_text("defaults: {delta: 3, coverage: 0.8}\nparts:\n"
                   "  - mesh: meshes/cup.ply\n    name: a\n    delta: 2mm\n    cell: abb-dual\n"
                   "  - meshes/sphere.ply\n")
    a, s = batch.load_catalogue(str(yml), defaults={"seed": "9"})
    assert a == {"name": "a", "mesh": str(folder / "cup.ply"), "where": f"{yml}: part 1",
                 "options": {"seed": 9, "delta": "2mm", "coverage": 0.8, "cell": "abb-dual"}}
    assert s["name"] == "sphere" and s["options"] == {"seed": 9, "delta": "3", "coverage": 0.8}

    # every key is an option of sightline.prepare or sightline.plan
    kinds = batch.option_kinds()
    assert kinds["seed"] == ("int", ("prepare", "plan")) and kinds["delta"][1] == ("prepare",)
    assert kinds["coverage"] == ("float", ("plan",)) and kinds["certify"][0] == "bool"

    def error(text, name="c.csv"):
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(batch.CatalogueError) as e:
            batch.load_catalogue(str(path))
        message = str(e.value)
        assert message.startswith(str(path)) and "\n" not in message
        return message

    assert "unknown option 'delt'" in error("mesh,delt\nmeshes/cup.ply,2mm\n")
    assert "no 'mesh' column" in error("name,delta\na,2mm\n")
    assert "line 3: --refine must be an integer" in error(
        "mesh,refine\nmeshes/cup.ply,2\nmeshes/sphere.ply,two\n")
    assert "'cup' is also used by" in error("mesh\nmeshes/cup.ply\nmeshes/cup.ply\n")
    assert "unknown key 'part'" in error("part:\n  - mesh: x.ply\n", "c.yaml")
    assert "not valid YAML (line 2): found character" in error("parts:\n\t- a.ply\n", "c.yaml")
    assert "part name 'a b'" in error("name,mesh\na b,meshes/cup.ply\n")

    # the command: a one-line error naming the file, exit 1, nothing written
    bad = tmp_path / "c.csv"
    bad.write_text("mesh,delt\nmeshes/cup.ply,2mm\n")
    run = batch_cli(cli, str(bad), "-o", str(tmp_path / "never"))
    assert run.returncode == batch.EXIT_ERROR
    assert run.stderr.strip().splitlines() == [
        f"sightline batch: error: {bad}: line 1: unknown option 'delt' (options: "
        f"{', '.join(sorted(kinds))})"]
    assert not (tmp_path / "never").exists()
