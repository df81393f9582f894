#!/usr/bin/env python3
"""Plan a part from Python: the generated cup (or a mesh given as argument), its figures, plan.json.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/plan_part.py [MESH] [-o plan.json]
        [--fit 200mm] [--delta 1mm] [--seed 1] [--cell abb-dual]
"""

import argparse
import sys
import time

import sightline


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("mesh", nargs="?", help="mesh file (default: the generated cup)")
    ap.add_argument("-o", "--output", default="plan.json", help="plan file (default plan.json)")
    ap.add_argument("--fit", default=None, help="scale the longest side to this length")
    ap.add_argument("--delta", default="1mm", help="largest point spacing (default 1mm)")
    ap.add_argument("--coverage", type=float, default=0.9, help="coverage target (default 0.9)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cell", default=None, help="robot cell: abb-dual, single-turntable, FILE")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    args = ap.parse_args()

    say = None if args.quiet else (lambda m: print(f"[sightline] {m}", file=sys.stderr))
    mesh = args.mesh if args.mesh else sightline.example_mesh("cup")
    try:
        t0 = time.perf_counter()
        part = sightline.prepare(mesh, delta=args.delta, fit=args.fit, seed=args.seed,
                                 progress=say)
        plan = sightline.plan(part, coverage=args.coverage, cell=args.cell, seed=args.seed,
                              progress=say)
        files = plan.save(args.output)
        seconds = time.perf_counter() - t0
    except (ValueError, FileNotFoundError, RuntimeError) as e:
        print(f"plan_part.py: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("plan_part.py: interrupted; nothing was written", file=sys.stderr)
        return 130

    print(f"{part.name}: {len(part)} points, {len(plan.positions)} viewpoints simulated")
    print(f"  greedy coverage C2 {plan.c2:.3f} C4 {plan.c4:.3f} C6 {plan.c6:.3f} AUC {plan.auc:.3f}")
    cover = plan.cover
    if cover is not None:
        print(f"  selected {cover['count']} views covering {100 * cover['coverage']:.2f} % "
              f"({'proved optimal' if cover['optimal'] else cover['stop']}): {plan.selected}")
    if plan.has_cell:
        print(f"  cell {plan.cell['name']}: cycle time {plan.cycle_time:.1f} s, "
              f"{len(files)} program files")
    elif plan.tour_seconds is not None:
        print(f"  tour {plan.tour_seconds:.1f} s (task space)")
    a = plan.visibility
    print(f"  visibility matrix {a.shape[0]} x {a.shape[1]}, {a.nnz} non-zeros")
    print(f"  wrote {args.output} in {seconds:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
