#!/usr/bin/env python3
"""Sampling at scale and the cost model of large parts (issue 18, docs/performance.md "Cost
model: large parts").

1. bench_sampling: the cost per accepted point of the batched Poisson pass against the plain
   sequential pass (the sampler of 83b0152, rebuilt in the benchmark), the dragon at 200, 400,
   600 and 800 mm and at 800 mm after two rounds of 4-to-1 midpoint subdivision (1.6 M triangles,
   written to a temporary folder and deleted: nothing is shipped).
2. `sightline plan` on the dragon at 200, 400 and 800 mm and on the subdivided one, under
   /usr/bin/time -v: sampling seconds, the planner's stage timings, rays, views, peak RSS, user +
   system CPU seconds and wall seconds, with /proc/loadavg beside each run.

Run from the repository: /usr/bin/python3 scripts/bench_sampling.py [--build build/release]
    [--mesh ../shared/models/dragon_100k.obj] [--reps 3] [--out docs/results/sampling-COMMIT]
Writes OUT.jsonl (bench_sampling's lines) and OUT-plan.jsonl (one line per plan).
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def time_v(cmd):
    """Runs cmd under /usr/bin/time -v; returns (stdout, stderr, {rss_mb, cpu_s, wall_s})."""
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("bench_sampling.py: %s failed:\n%s" % (" ".join(cmd), p.stderr[-2000:]))
    err = p.stderr

    def field(name):
        m = re.search(r"^\s*%s: (.*)$" % re.escape(name), err, re.M)
        return m.group(1).strip() if m else None

    wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")
    wall_s = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
    stats = {"peak_rss_mb": int(field("Maximum resident set size (kbytes)")) / 1024.0,
             "cpu_s": float(field("User time (seconds)")) + float(field("System time (seconds)")),
             "wall_s": wall_s}
    return p.stdout, err, stats


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build/release")
    ap.add_argument("--mesh", default="../shared/models/dragon_100k.obj")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--plan-sizes", default="200,400,800")
    ap.add_argument("--skip-sampling", action="store_true")
    ap.add_argument("--plan-args", default="",
                    help="extra plan options, e.g. '--coverage 0' (no set cover or tour)")
    ap.add_argument("--out", required=True, help="prefix, e.g. docs/results/sampling-abc1234")
    a = ap.parse_args()
    bench = os.path.join(a.build, "bench", "bench_sampling")
    cli = os.path.join(a.build, "apps", "sightline", "sightline")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="bench_sampling_") as tmp:
        sub = os.path.join(tmp, "dragon_sub2_800mm.obj")
        cmd = [bench, "--mesh", a.mesh, "--reps", str(a.reps), "--subdivide-at", "800",
               "--write-subdivided", sub]
        if a.skip_sampling:  # only write the subdivided mesh
            cmd += ["--sizes", "", "--reps", "1"]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit("bench_sampling.py: bench_sampling failed:\n" + p.stderr)
        if not a.skip_sampling:
            with open(a.out + ".jsonl", "w") as f:
                f.write(p.stdout)
            print(p.stdout, end="")
        runs = [(a.mesh, ["--fit", s + "mm"], "dragon %s mm" % s)
                for s in a.plan_sizes.split(",") if s]
        runs.append((sub, ["--units", "m"], "dragon 800 mm, 2x subdivided"))
        with open(a.out + "-plan.jsonl", "w") as f:
            for mesh, extra, name in runs:
                before = loadavg()
                out, err, st = time_v([cli, "plan", mesh] + extra + a.plan_args.split() +
                                      ["-o", os.path.join(tmp, "plan.json"), "--json", "-q"])
                d = json.loads(out)
                row = {"case": name, "commit": commit, "plan_args": a.plan_args, "points": d["input"]["points"],
                       "triangles": d["input"]["mesh_stats"]["triangles"],
                       "sampling_s": d["input"]["sampling_seconds"],
                       "timings_s": d["timings"], "rays_cast": d["statistics"]["rays_cast"],
                       "viewpoints_simulated": d["statistics"]["viewpoints_simulated"],
                       "poses_simulated": d["statistics"].get("poses_simulated"),
                       "views": d.get("selected", {}).get("count"), "auc": d.get("evaluation", {}).get("auc"),
                       "c6": d.get("evaluation", {}).get("c6"), "loadavg_before": before,
                       "loadavg_after": loadavg()}
                row.update(st)
                f.write(json.dumps(row) + "\n")
                f.flush()
                print(json.dumps(row))


if __name__ == "__main__":
    main()
