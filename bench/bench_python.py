#!/usr/bin/env python3
"""Python against the command line on the same plan, and the zero-copy evidence (docs/python.md).

1. End to end, interleaved, median of N: `sightline plan MESH --fit 200mm -q -o plan.json` as a
   process, against a Python process doing `prepare` + `plan(output=...)` with the same options
   (interpreter start and `import sightline` included). Also, inside one Python process, the
   wall time of the `sightline.plan()` call against the library's own plan_part time
   (Plan.seconds): the wrapper's overhead alone.
2. A ~100 k-point part: the points' numpy data pointer against the C++ address, the visibility
   matrix's indices against the C++ row array, and the bytes numpy allocated (tracemalloc) while
   handing them over.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/bench_python.py \
        [--cli build/release/apps/sightline/sightline] [--mesh ../shared/models/dragon_100k.obj]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np
import scipy.sparse  # noqa: F401 (imported before tracemalloc starts)

import sightline

PY_JOB = """
import sys, sightline
part = sightline.prepare(sys.argv[1], fit=sys.argv[2])
sightline.plan(part, output=sys.argv[3])
"""


def timed(cmd, env=None):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    return time.perf_counter() - t0


def main() -> int:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.path.join(root, "build/release/apps/sightline/sightline"))
    ap.add_argument("--mesh", default=os.path.join(root, "../shared/models/dragon_100k.obj"))
    ap.add_argument("--fit", default="200mm")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--zero-copy-fit", default="300mm",
                    help="fit of the ~100 k-point part of the zero-copy check (delta 1mm)")
    ap.add_argument("--zero-copy-only", action="store_true", help="skip the timing")
    args = ap.parse_args()
    if not args.zero_copy_only:
        timing(args)
    zero_copy(args)
    return 0


def timing(args) -> None:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(sightline.__file__))
    out = tempfile.mkdtemp(prefix="bench_python_")
    cli_t, py_t, call_t, lib_t = [], [], [], []
    part = sightline.prepare(args.mesh, fit=args.fit)
    for r in range(args.runs):
        cli_t.append(timed([args.cli, "plan", args.mesh, "--fit", args.fit, "-q", "-o",
                            os.path.join(out, "cli.json")]))
        py_t.append(timed([sys.executable, "-c", PY_JOB, args.mesh, args.fit,
                           os.path.join(out, "py.json")], env))
        t0 = time.perf_counter()
        plan = sightline.plan(part)
        call_t.append(time.perf_counter() - t0)
        lib_t.append(plan.seconds)
    docs = []
    for name in ("cli.json", "py.json"):
        with open(os.path.join(out, name)) as f:
            d = json.load(f)
        docs.append([v["viewpoint"] for v in d["selected"]["views"]])
    med = {k: statistics.median(v) for k, v in
           (("cli_process", cli_t), ("python_process", py_t), ("plan_call", call_t),
            ("plan_part", lib_t))}
    print(f"end to end ({args.runs} runs, interleaved, median): CLI {med['cli_process']:.3f} s, "
          f"Python {med['python_process']:.3f} s "
          f"({100 * (med['python_process'] / med['cli_process'] - 1):+.2f} %)")
    print(f"in process: sightline.plan() {med['plan_call']:.3f} s vs plan_part "
          f"{med['plan_part']:.3f} s ({100 * (med['plan_call'] / med['plan_part'] - 1):+.2f} %)")
    print(f"same selected views and tour: {docs[0] == docs[1]}")
    print("raw:", json.dumps({"cli": cli_t, "python": py_t, "call": call_t, "plan_part": lib_t}))


def zero_copy(args) -> None:

    big = sightline.prepare(args.mesh, fit=args.zero_copy_fit, delta="1mm")
    plan = sightline.plan(big, coverage=0)
    plan.visibility  # warm-up: the first call looks up scipy.sparse's classes
    tracemalloc.start()
    pts = big.points
    normals = big.normals
    a = plan.visibility
    allocated, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    same_points = pts.__array_interface__["data"][0] == big._points_address()
    same_indices = a.indices.__array_interface__["data"][0] == plan._indices_address()
    print(f"zero copy: {len(big)} points ({pts.nbytes + normals.nbytes} bytes of points and "
          f"normals), points at the C++ address: {same_points}; visibility {a.shape[0]} x "
          f"{a.shape[1]}, nnz {a.nnz} (indices {a.indices.nbytes} bytes) at the C++ address: "
          f"{same_indices}; numpy allocated {peak} bytes at peak while handing over "
          f"(the nnz-byte bool data {a.data.nbytes} + indptr {a.indptr.nbytes} as int32)")


if __name__ == "__main__":
    sys.exit(main())
