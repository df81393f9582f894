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

With --baseline BIN (e.g. main's build), step 2 is paired: each run scans with BIN and with --bin
one after the other (the order alternating), same plan and seed, so a shared machine's load hits
both alike; OUT gets `ab` with each pair and the median ratios (wall and processor time).
--scan-only stops after step 2.

Usage: scripts/bench_scan.py [--model PATH] [--runs 3] [--bin BIN] [--baseline BIN] [--scan-only]
                             [--out JSON] [--work DIR]
"""
import argparse
import filecmp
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


def write(path, out):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        json.dump(out, f, indent=1)


def scan_once(binary, plan, folder, seed):
    before = load()
    sh([binary, "scan", plan, "-o", folder, "--pose-error", "6mm", "--pose-error-angle", "0.4deg",
        "--seed", str(seed), "-q"])
    doc = json.load(open(os.path.join(folder, "scan.json")))
    return {"points": doc["totals"]["points"], "seconds": doc["seconds"],
            "cpu_seconds": doc["cpu_seconds"], "points_per_second": doc["points_per_second"],
            "load_before": before, "load_after": load()}


def paired(a, plan, work):
    """Scans with the baseline binary and with --bin in turn; the ratios new / baseline."""
    pairs = []
    for r in range(a.runs):
        first_new = r % 2 == 1
        runs = {}
        for which in (["new", "baseline"] if first_new else ["baseline", "new"]):
            binary = a.bin if which == "new" else a.baseline
            runs[which] = scan_once(binary, plan, os.path.join(work, "ab_" + which), r + 1)
        same = filecmp.cmp(os.path.join(work, "ab_new", "merged_part.ply"),
                           os.path.join(work, "ab_baseline", "merged_part.ply"), shallow=False)
        pairs.append({"seed": r + 1, "first": "new" if first_new else "baseline", **runs,
                      "speedup_wall": runs["baseline"]["seconds"] / runs["new"]["seconds"],
                      "speedup_cpu": runs["baseline"]["cpu_seconds"] / runs["new"]["cpu_seconds"],
                      "same_merged_cloud": same})
    return {"baseline": a.baseline, "pairs": pairs,
            "speedup_wall_median": statistics.median(p["speedup_wall"] for p in pairs),
            "speedup_cpu_median": statistics.median(p["speedup_cpu"] for p in pairs),
            "new_points_per_second_median": statistics.median(
                p["new"]["points_per_second"] for p in pairs),
            "baseline_points_per_second_median": statistics.median(
                p["baseline"]["points_per_second"] for p in pairs)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default=os.path.join(ROOT, "..", "shared", "models", "dragon_100k.obj"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "apps", "sightline", "sightline"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "results", "scan_dragon.json"))
    ap.add_argument("--work", default=None)
    ap.add_argument("--baseline", default=None)
    ap.add_argument("--scan-only", action="store_true")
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
    if a.baseline:
        out["ab"] = paired(a, plan, work)
    if a.scan_only:
        write(a.out, out)
        print(json.dumps({k: out[k] for k in out if k != "scans"}, indent=1))
        return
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
    write(a.out, out)
    print(json.dumps({k: out[k] for k in ("points_per_second_median", "points_per_cpu_second_median",
                                          "check", "gaps")}, indent=1))


if __name__ == "__main__":
    main()
