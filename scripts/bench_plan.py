#!/usr/bin/python3
"""End-to-end plan benchmark (docs/cover.md, "Benchmark: the plan a user waits for").

Runs `sightline plan MODEL --fit 200mm --seed 1` with the defaults on every mesh of a folder,
RUNS times each, and reports per model the median wall time of the whole command, the paper's T
(timings.total: everything but surface sampling), the selection time (set cover + tour) and the
set cover's outcome. With --baseline BIN, the same runs with another build of the CLI, interleaved
(A B A B ...) so both see the same machine; ratios are taken per model on the medians.

Usage: scripts/bench_plan.py MODELS_DIR [--runs 3] [--bin BIN] [--baseline BIN] [--out JSON]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_once(binary, mesh, out_json, extra):
    cmd = [binary, "plan", mesh, "--fit", "200mm", "--seed", "1", "-o", out_json, "-q"] + extra
    t0 = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit(f"bench_plan: {' '.join(cmd)} failed: {proc.stderr.strip()}")
    with open(out_json) as f:
        doc = json.load(f)
    sel = doc.get("selected", {})
    return {
        "wall": wall,
        "T": doc["timings"]["total"],
        "selection": doc["timings"].get("selection", 0.0),
        "sampling": doc["input"]["sampling_seconds"],
        "count": sel.get("count"),
        "coverage": sel.get("coverage"),
        "stop": sel.get("stop"),
        "optimal": sel.get("optimal"),
        "lower_bound": sel.get("lower_bound"),
        "tour_stop": doc.get("tour", {}).get("stop"),
        "auc": doc["evaluation"]["auc"],
        "deterministic": doc.get("reproducible", {}).get("deterministic"),
    }


def summarise(runs):
    med = lambda k: statistics.median(r[k] for r in runs)
    first = runs[0]
    return {
        "wall_median": med("wall"),
        "T_median": med("T"),
        "selection_median": med("selection"),
        "sampling_median": med("sampling"),
        "count": first["count"],
        "coverage": first["coverage"],
        "stop": first["stop"],
        "optimal": first["optimal"],
        "lower_bound": first["lower_bound"],
        "tour_stop": first["tour_stop"],
        "auc": first["auc"],
        "deterministic": first["deterministic"],
        "same_plan_every_run": all(
            (r["count"], r["coverage"], r["auc"]) == (first["count"], first["coverage"], first["auc"])
            for r in runs),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("models")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build/release/apps/sightline/sightline"))
    ap.add_argument("--baseline", help="another build of the CLI, run interleaved")
    ap.add_argument("--out", help="write the results as JSON here")
    args = ap.parse_args()
    meshes = sorted(f for f in os.listdir(args.models) if f.endswith((".obj", ".ply", ".stl", ".off")))
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip() != ""
    result = {"commit": commit + ("+dirty" if dirty else ""), "runs": args.runs,
              "load_average_at_start": os.getloadavg(), "models": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for mesh in meshes:
            path = os.path.join(args.models, mesh)
            a, b = [], []
            for r in range(args.runs):
                a.append(run_once(args.bin, path, os.path.join(tmp, "a.json"), []))
                if args.baseline:
                    b.append(run_once(args.baseline, path, os.path.join(tmp, "b.json"), []))
            entry = {"new": summarise(a)}
            if b:
                entry["baseline"] = summarise(b)
            result["models"][mesh] = entry
            n = entry["new"]
            line = (f"{mesh}: wall {n['wall_median']:.2f} s, T {n['T_median']:.2f} s, selection "
                    f"{n['selection_median']:.3f} s, {n['count']} views ({n['stop']}, bound "
                    f"{n['lower_bound']}), tour {n['tour_stop']}")
            if b:
                o = entry["baseline"]
                line += (f" | baseline wall {o['wall_median']:.2f} s, selection "
                         f"{o['selection_median']:.2f} s, {o['count']} views")
            print(line, flush=True)
    models = result["models"].values()
    new = [m["new"] for m in models]
    result["summary"] = {
        "mean_wall": statistics.mean(m["wall_median"] for m in new),
        "mean_T": statistics.mean(m["T_median"] for m in new),
        "median_selection_over_T": statistics.median(m["selection_median"] / m["T_median"] for m in new),
        "proved_optimal": sum(bool(m["optimal"]) for m in new),
        "deterministic": sum(bool(m["deterministic"]) for m in new),
        "load_average_at_end": os.getloadavg(),
    }
    if args.baseline:
        base = [m["baseline"] for m in models]
        result["summary"]["baseline_mean_wall"] = statistics.mean(m["wall_median"] for m in base)
        result["summary"]["baseline_median_selection_over_T"] = statistics.median(
            m["selection_median"] / m["T_median"] for m in base)
        result["summary"]["same_counts_as_baseline"] = sum(
            m["new"]["count"] == m["baseline"]["count"] for m in models)
    print(json.dumps(result["summary"]))
    if args.out:
        with open(args.out + ".tmp", "w") as f:
            json.dump(result, f, indent=1)
        os.replace(args.out + ".tmp", args.out)


if __name__ == "__main__":
    main()
