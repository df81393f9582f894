#!/usr/bin/python3
"""Per-model comparison of a `sightline bench` run (its bench.json) against the issue's targets.

Usage: scripts/bench_summary.py BENCH_DIR

Prints a Markdown table: mean AUC per method, the sparse margin over the better baseline, the
seeds on which the sparse method beats both baselines (paired by seed: same surface points), and
the ratio of the sparse median runtime to the faster baseline's median, then the means the
targets name. Only the standard library; reads the JSON the bench command writes.
"""
import collections
import json
import statistics
import sys


def main(argv):
    if len(argv) < 2:
        sys.exit("usage: bench_summary.py BENCH_DIR")
    path = argv[1] + "/bench.json"
    try:
        with open(path) as f:
            runs = json.load(f)["runs"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"{path}: cannot read a bench result ({e})")
    auc = collections.defaultdict(dict)
    secs = collections.defaultdict(dict)
    c6 = collections.defaultdict(list)
    for r in runs:
        key = (r["model"], r["method"])
        auc[key][r["run"]] = r["evaluation"]["auc"]
        secs[key][r["run"]] = r["timings"]["total"]
        c6[r["method"]].append(r["evaluation"]["c6"])
    models = sorted({m for m, _ in auc})
    baselines = ["offset-dof", "potential-field"]
    print("| model | sparse AUC | offset DOF AUC | potential field AUC | sparse - best baseline "
          "| seeds won | sparse T (median s) | T / faster baseline |")
    print("|---|---|---|---|---|---|---|---|")
    met_auc = met_time = 0
    sparse_times = []
    for m in models:
        sp = auc[(m, "sparse")]
        means = {k: statistics.mean(auc[(m, k)].values()) for k in ["sparse"] + baselines}
        best = max(means[b] for b in baselines)
        won = sum(all(sp[s] >= auc[(m, b)][s] for b in baselines) for s in sp)
        t_sp = statistics.median(secs[(m, "sparse")].values())
        t_fast = min(statistics.median(secs[(m, b)].values()) for b in baselines)
        sparse_times.extend(secs[(m, "sparse")].values())
        ratio = t_sp / t_fast
        met_auc += means["sparse"] >= best
        met_time += ratio <= 1 / 3
        print(f"| {m} | {means['sparse']:.4f} | {means['offset-dof']:.4f} | "
              f"{means['potential-field']:.4f} | {means['sparse'] - best:+.4f} | {won}/{len(sp)} | "
              f"{t_sp:.3f} | {ratio:.2f} |")
    print()
    print(f"Sparse AUC at least both baselines': {met_auc} of {len(models)} models. "
          f"Runtime at most a third of the faster baseline's: {met_time} of {len(models)}. "
          f"Mean sparse C_6 {statistics.mean(c6['sparse']):.3f}, "
          f"mean sparse T {statistics.mean(sparse_times):.3f} s.")


if __name__ == "__main__":
    main(sys.argv)
