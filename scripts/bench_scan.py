#!/usr/bin/python3
"""The scan loop benchmark (docs/scan.md): the dragon's plan scanned, checked, its gaps planned.

1. `plan MODEL --fit 200mm` (defaults, seed 1);
2. `scan` with the default noise and a 6 mm / 0.4 deg robot pose error (full pixel grid; the
   virtual scanner's points/s is its own timing, scan.json `points_per_second`), RUNS times;
3. `check` of the scans from the plan's poses: measured coverage after and before alignment
   against the planned coverage, each view's correction against the pose error drawn;
4. the gaps: the check again without the last view's scan (a capture lost), `plan --measured`
   back to the coverage target, the new views scanned and checked, and the union of what both
   checks measured (from their `measured_points` runs) against the target.
Raw figures go to OUT (JSON), with the commit and `uptime` beside every figure.

Usage: scripts/bench_scan.py [--model PATH] [--runs 3] [--bin BIN] [--out JSON] [--work DIR]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sh(cmd):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        sys.exit(f"bench_scan: {' '.join(cmd)} failed: {proc.stderr.strip()}")
    return proc.stdout


def load():
    return open("/proc/loadavg").read().split()[0]


def dist(a, b):
    return math.dist(a["position"], b["position"])


def angle(a, b):  # between two unit quaternions [x, y, z, w], degrees
    d = abs(sum(x * y for x, y in zip(a["orientation"], b["orientation"])))
    return math.degrees(2 * math.acos(min(1.0, d)))


def measured_set(check):
    s = set()
    for a, n in check["measured_points"]["runs"]:
        s.update(range(a, a + n))
    return s, check["measured_points"]["of"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=os.path.join(ROOT, "..", "shared", "models", "dragon_100k.obj"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "apps", "sightline", "sightline"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "scan_dragon.json"))
    ap.add_argument("--work", default=None)
    a = ap.parse_args()
    work = a.work or tempfile.mkdtemp(prefix="sightline_bench_scan_")
    os.makedirs(work, exist_ok=True)
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                            stdout=subprocess.PIPE, text=True).stdout.strip()
    S, model = a.bin, a.model
    plan = os.path.join(work, "plan.json")
    sh([S, "plan", model, "--fit", "200mm", "--seed", "1", "-o", plan, "-q"])
    planned = json.load(open(plan))["selected"]
    target = planned["target"]
    out = {"commit": commit, "model": os.path.basename(model), "fit": "200mm",
           "views": planned["count"], "planned_coverage": planned["coverage"], "target": target,
           "pose_error": "6mm, 0.4deg", "noise": "default (docs/scan.md)", "scans": []}
    scans = os.path.join(work, "scans")
    for r in range(a.runs):
        before = load()
        sh([S, "scan", plan, "-o", scans, "--pose-error", "6mm", "--pose-error-angle", "0.4deg",
            "--seed", str(r + 1), "-q"])
        doc = json.load(open(os.path.join(scans, "scan.json")))
        out["scans"].append({"seed": r + 1, "points": doc["totals"]["points"],
                             "rays": doc["totals"]["rays"], "seconds": doc["seconds"],
                             "points_per_second": doc["points_per_second"],
                             "cpu_seconds": doc["cpu_seconds"], "threads": doc["threads"],
                             "points_per_cpu_second": doc["totals"]["points"] / doc["cpu_seconds"],
                             "load_before": before, "load_after": load()})
    out["points_per_second_median"] = statistics.median(s["points_per_second"] for s in out["scans"])
    out["points_per_cpu_second_median"] = statistics.median(
        s["points_per_cpu_second"] for s in out["scans"])
    files = sorted(f for f in os.listdir(scans) if f.endswith("_scanner.ply"))
    check = os.path.join(work, "check.json")
    before = load()
    sh([S, "check", model, *[os.path.join(scans, f) for f in files], "--plan", plan, "-o", check, "-q"])
    c = json.load(open(check))
    truth = json.load(open(os.path.join(scans, "scan.json")))["views"]
    out["check"] = {"measured_after_alignment": c["coverage"]["measured"],
                    "measured_before_alignment": c["coverage"]["before_alignment"],
                    "min_nn_after_alignment": c["coverage"]["min_nn"],
                    "planned": c["coverage"]["planned"],
                    "points_after_minus_planned": 100 * (c["coverage"]["measured"] - c["coverage"]["planned"]),
                    "deviation_mm": c["deviation_mm"], "overlap": c["overlap"],
                    "unmeasured_regions": c["unmeasured"]["regions"],
                    "views": [{"view": v["view"], "correction_mm": v["correction_mm"],
                               "correction_deg": v["correction_deg"], "converged": v["converged"],
                               "pose_error_m": t["error_m"], "pose_error_deg": t["error_deg"],
                               "residual_mm": 1e3 * dist(v["aligned"], t["actual"]),
                               "residual_deg": angle(v["aligned"], t["actual"])}
                              for v, t in zip(c["views"], truth)],
                    "seconds": c["seconds"], "load_before": before, "load_after": load()}
    # The gaps: the last view's scan lost.
    lost = os.path.join(work, "check_lost.json")
    sh([S, "check", model, *[os.path.join(scans, f) for f in files[:-1]], "--plan", plan, "-o", lost, "-q"])
    cl = json.load(open(lost))
    gaps = os.path.join(work, "gaps.json")
    sh([S, "plan", model, "--fit", "200mm", "--seed", "1", "--measured", lost, "-o", gaps, "-q"])
    g = json.load(open(gaps))
    gscans = os.path.join(work, "gap_scans")
    sh([S, "scan", gaps, "-o", gscans, "--pose-error", "6mm", "--pose-error-angle", "0.4deg",
        "--seed", "9", "-q"])
    gfiles = sorted(f for f in os.listdir(gscans) if f.endswith("_scanner.ply"))
    gcheck = os.path.join(work, "check_gaps.json")
    sh([S, "check", model, *[os.path.join(gscans, f) for f in gfiles], "--plan", gaps, "-o", gcheck, "-q"])
    m1, n = measured_set(cl)
    m2, _ = measured_set(json.load(open(gcheck)))
    out["gaps"] = {"measured_without_last_view": cl["coverage"]["measured"],
                   "added_views": g["selected"]["count"],
                   "predicted_total": g["measured"]["coverage_total"],
                   "measured_total_after_rescan": len(m1 | m2) / n,
                   "target": target, "load": load()}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps({k: out[k] for k in ("points_per_second_median", "points_per_cpu_second_median",
                                          "check", "gaps")}, indent=1))


if __name__ == "__main__":
    main()
