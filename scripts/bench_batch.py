#!/usr/bin/env python3
"""Benchmark of `sightline batch` (docs/batch.md): a catalogue of 20 generated parts planned by
the batch on an embedded local cluster of 2 workers (one library thread each), against the same
plans one after another in one process with one thread each, in the same run (paired, the order
alternating: sequential, batch, batch, sequential, ...).

Figures: speedup = sequential wall / batch wall; scheduling overhead = 1 - (sum of the tasks'
own seconds) / (workers x batch wall), i.e. the share of the workers' time not spent planning
(cluster start, dispatch, results table, idle workers at the end); also the cost of a task that
does nothing (a rerun where every part is skipped) and of rewriting a 10 000-row results table.

Run from the build: PYTHONPATH=build/release/python /usr/bin/python3 scripts/bench_batch.py
    [--rounds 2] [--workers 2] [--out docs/results/batch-COMMIT.json]
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import sightline
from sightline import batch

# Parts whose set cover ends by its own stop rule in well under a second (no safety cap binds,
# so the plans cannot depend on the machine's load); the caps are raised to 120 s anyway.
SHAPES = [("cup", [120, 130, 140, 150, 160, 170, 180, 190, 200, 220]),
          ("sphere", [250, 300, 320, 350]),
          ("cavity-box", [200, 220, 250, 270, 300, 320])]
CAPS = {"scp_time": "120s", "tour_time": "120s"}


def catalogue(folder):
    """20 parts: cups, spheres and boxes of several sizes at delta 1.5 mm, seeds 1..20."""
    os.makedirs(os.path.join(folder, "meshes"), exist_ok=True)
    lines = ["name,mesh,delta,fit,seed,scp-time,tour-time"]
    seed = 1
    for shape, fits in SHAPES:
        sightline.example_mesh(shape).save(os.path.join(folder, "meshes", f"{shape}.ply"))
        for fit in fits:
            lines.append(f"{shape}-{fit},meshes/{shape}.ply,1.5mm,{fit}mm,{seed},"
                         f"{CAPS['scp_time']},{CAPS['tour_time']}")
            seed += 1
    path = os.path.join(folder, "catalogue.csv")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def load():
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


def sequential(entries, out):
    """The same plans one after another, one library thread each, in this process."""
    os.makedirs(out, exist_ok=True)
    t0 = time.perf_counter()
    per_part, cpu, selected = {}, {}, {}
    for e in entries:
        t = time.perf_counter()
        c = time.process_time()
        opts = e["options"]
        part = sightline.prepare(e["mesh"], delta=opts["delta"], fit=opts["fit"],
                                 seed=opts["seed"], threads=1)
        plan = sightline.plan(part, seed=opts["seed"], threads=1, **CAPS)
        plan.save(os.path.join(out, e["name"] + ".json"))
        per_part[e["name"]] = time.perf_counter() - t
        cpu[e["name"]] = time.process_time() - c
        selected[e["name"]] = plan.selected
    return time.perf_counter() - t0, per_part, cpu, selected


def batched(path, out, workers):
    t0 = time.perf_counter()
    summary = batch.run_batch(path, out, workers=workers, threads_per_worker=1, progress=None)
    wall = time.perf_counter() - t0
    assert summary["exit"] == 0, summary["counts"]
    rows = {r["part"]: r for r in summary["parts"]}
    return wall, summary, rows


def table_rewrite_seconds(folder, rows=10000):
    entries = [{"name": f"part-{i:05d}", "mesh": f"/shared/parts/part-{i:05d}.stl"}
               for i in range(rows)]
    table = batch.ResultsTable(folder, entries, "catalogue.csv")
    for e in entries:
        table.update({"part": e["name"], "status": "planned", "views": 12, "coverage": 0.9312,
                      "tour_seconds": 23.4, "cycle_seconds": None, "seconds": 4.321,
                      "error": None, "mesh": e["mesh"], "plan": f"parts/{e['name']}/plan.json",
                      "worker": "tcp://10.0.0.1:40000"})
    times = []
    for _ in range(5):
        t = time.perf_counter()
        table.write()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=2, help="pairs of (sequential, batch) runs")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", help="raw results JSON (default: print only)")
    args = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    commit = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    work = tempfile.mkdtemp(prefix="bench_batch_")
    path = catalogue(work)
    entries = batch.load_catalogue(path)
    runs = []
    reference = None
    for r in range(args.rounds):
        order = ["sequential", "batch"] if r % 2 == 0 else ["batch", "sequential"]
        for kind in order:
            before = load()
            out = os.path.join(work, f"{kind}-{r}")
            if kind == "sequential":
                wall, per_part, cpu, selected = sequential(entries, out)
                run = {"kind": kind, "wall_seconds": wall, "part_seconds": per_part,
                       "part_cpu_seconds": cpu, "sum_cpu_seconds": sum(cpu.values())}
                reference = reference or selected
                assert selected == reference
            else:
                wall, summary, rows = batched(path, out, args.workers)
                work_s = sum(row["seconds"] for row in rows.values())
                t = summary["timings"]
                cpu = {task["part"]: task["cpu_seconds"] for task in t["tasks"]}
                run = {"kind": kind, "wall_seconds": wall, "workers": t["workers"],
                       "part_seconds": {n: row["seconds"] for n, row in rows.items()},
                       "part_cpu_seconds": cpu, "sum_cpu_seconds": sum(cpu.values()),
                       "client_cpu_seconds": summary["client_cpu_seconds"],
                       "sum_task_seconds": work_s,
                       "overhead": 1 - work_s / (t["workers"] * wall),
                       "cluster_start_seconds": t["cluster_seconds"],
                       "catalogue_seconds": t["catalogue_seconds"],
                       "tasks_seconds": t["tasks_seconds"],
                       "overhead_after_start": 1 - work_s / (t["workers"] * t["tasks_seconds"]),
                       "table_writes": summary["table_writes"],
                       "table_write_seconds": summary["table_write_seconds"]}
                # every batch plan is the sequential plan
                for n, row in rows.items():
                    doc = json.loads(open(os.path.join(out, "parts", n, "plan.json")).read())
                    assert [v["viewpoint"] for v in doc["selected"]["views"]] == reference[n], n
                    assert doc["reproducible"]["deterministic"], n
                # a rerun: every part skipped (hash of the mesh + options), the per-task cost
                t0 = time.perf_counter()
                again = batch.run_batch(path, out, workers=args.workers, progress=None)
                assert again["counts"] == {"skipped": len(entries)}
                run["rerun_all_skipped_seconds"] = time.perf_counter() - t0
                run["rerun_tasks_seconds"] = again["timings"]["tasks_seconds"]
            run["load_before"], run["load_after"] = before, load()
            runs.append(run)
            print(f"{kind:10s} {run['wall_seconds']:7.2f} s  load {before[0]:.2f} -> "
                  f"{run['load_after'][0]:.2f}"
                  + (f"  overhead {run['overhead'] * 100:.1f} % (after start "
                     f"{run['overhead_after_start'] * 100:.1f} %), cluster start "
                     f"{run['cluster_start_seconds']:.2f} s, rerun (all skipped) "
                     f"{run['rerun_all_skipped_seconds']:.2f} s" if kind == "batch" else ""),
                  flush=True)
    seq = [r for r in runs if r["kind"] == "sequential"]
    bat = [r for r in runs if r["kind"] == "batch"]
    pairs = [s["wall_seconds"] / b["wall_seconds"] for s, b in zip(seq, bat)]
    per_part = [statistics.median(r["part_seconds"].values()) for r in seq]
    result = {
        "commit": commit, "parts": len(entries), "workers": args.workers,
        "cpu_count": os.cpu_count(), "runs": runs,
        "speedup_per_pair": pairs, "speedup_median": statistics.median(pairs),
        "overhead_median": statistics.median(r["overhead"] for r in bat),
        "overhead_after_start_median": statistics.median(r["overhead_after_start"] for r in bat),
        "cpu_ratio_batch_over_sequential": statistics.median(
            b["sum_cpu_seconds"] / s["sum_cpu_seconds"] for s, b in zip(seq, bat)),
        "sequential_part_seconds_median": statistics.median(per_part),
        "sequential_part_seconds_mean": statistics.mean(
            statistics.mean(r["part_seconds"].values()) for r in seq),
        "rerun_seconds_per_skipped_task": statistics.median(
            r["rerun_tasks_seconds"] / len(entries) for r in bat),
        "results_table_10000_rows_write_seconds": table_rewrite_seconds(work),
    }
    print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=1))
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=1)
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
