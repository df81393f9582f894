#!/usr/bin/env bash
# Fuzzes every parser with libFuzzer (clang-14, ASan + UBSan + leak checks): PLY, OBJ, STL, OFF,
# sensor YAML, cell YAML, views JSON and plan.json read back. Usage:
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET=600] [TARGET...]
# Seeds: the shipped data files plus parts, views and a plan generated here by the release build
# (scripts/setup.sh builds it). An input slower than 1 s, a crash, a leak, a sanitizer report or a
# raw (non-sightline) exception is a finding: libFuzzer stops and writes the input to
# build/fuzz/findings/. A summary line per target is appended to build/fuzz/summary.txt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-600}"
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(ply obj stl off sensor_yaml cell_yaml views_json plan_json)
fi
SIGHTLINE_SKIP_BUILD=1 "$root/scripts/setup.sh"
for p in clang-14 libfuzzer-14-dev libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    { echo "fuzz: needs Debian package $p (apt-get install $p)" >&2; exit 1; }
done
build="$root/build/fuzz"
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_CXX_FLAGS="$san" -DCMAKE_C_FLAGS="$san" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DSIGHTLINE_BUILD_FUZZERS=ON -DSIGHTLINE_BUILD_TESTS=OFF -DSIGHTLINE_BUILD_BENCH=OFF \
    -DSIGHTLINE_BUILD_PYTHON=OFF -DSIGHTLINE_BUILD_BASELINES=OFF >/dev/null
fi
cmake --build "$build" --parallel "$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

# Seed corpora.
release="$root/build/release/apps/sightline/sightline"
[ -x "$release" ] || "$root/scripts/setup.sh" >/dev/null
seeds="$build/seeds"
mkdir -p "$seeds"/{ply,obj,stl,off,sensor_yaml,cell_yaml,views_json,plan_json} "$build/findings"
gen="$build/generated"
mkdir -p "$gen"
for shape in cup sphere cavity-box deep-hole; do
  [ -f "$gen/$shape.ply" ] || "$release" example --shape "$shape" -o "$gen/$shape.ply" 2>/dev/null
done
[ -f "$gen/plan.json" ] || "$release" plan "$gen/sphere.ply" --coverage 0.8 -o "$gen/plan.json" -q >/dev/null
python3 - "$gen" "$seeds" <<'PY'
import struct, sys, pathlib
gen, seeds = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
# A small closed tetrahedron in every format (ASCII and binary), plus the generated PLY parts.
v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
f = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
(seeds / "obj/tet.obj").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) +
                                   "".join(f"f {a+1}/1/1 {b+1} {c+1}\n" for a, b, c in f))
(seeds / "off/tet.off").write_text("OFF\n4 4 0\n" + "".join(f"{x} {y} {z}\n" for x, y, z in v) +
                                   "".join(f"3 {a} {b} {c}\n" for a, b, c in f))
head = ("ply\nformat {}\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 4\nproperty list uchar int vertex_indices\nend_header\n")
(seeds / "ply/tet_ascii.ply").write_text(head.format("ascii 1.0") +
    "".join(f"{x} {y} {z}\n" for x, y, z in v) + "".join(f"3 {a} {b} {c}\n" for a, b, c in f))
body = b"".join(struct.pack("<3f", *p) for p in v) + b"".join(struct.pack("<B3i", 3, *t) for t in f)
(seeds / "ply/tet_le.ply").write_bytes(head.format("binary_little_endian 1.0").encode() + body)
def facet(t):
    return "facet normal 0 0 0\nouter loop\n" + "".join(
        f"vertex {v[i][0]} {v[i][1]} {v[i][2]}\n" for i in t) + "endloop\nendfacet\n"
(seeds / "stl/tet_ascii.stl").write_text("solid t\n" + "".join(facet(t) for t in f) + "endsolid t\n")
tris = b"".join(struct.pack("<12fH", 0, 0, 0, *v[a], *v[b], *v[c], 0) for a, b, c in f)
(seeds / "stl/tet_binary.stl").write_bytes(b"\0" * 80 + struct.pack("<I", len(f)) + tris)
for p in gen.glob("*.ply"):
    if p.stat().st_size < 64 * 1024:
        (seeds / "ply" / p.name).write_bytes(p.read_bytes())
# The generated plan, its mesh renamed to the harness's part.ply.
import json
plan = json.loads((gen / "plan.json").read_text())
plan["input"]["mesh"] = "part.ply"
(seeds / "plan_json/plan.json").write_text(json.dumps(plan))
PY
cp "$root"/data/sensors/*.yaml "$seeds/sensor_yaml/"
cp "$root"/data/cells/*.yaml "$seeds/cell_yaml/"
cp "$root"/data/examples/*.json "$seeds/views_json/"

# Appended to, so that two invocations (two targets at a time on two cores) share one summary.
summary="$build/summary.txt"
echo "# $(date -u '+%F %T') commit $(git -C "$root" rev-parse --short HEAD), load $(cut -d' ' -f1 /proc/loadavg)" >>"$summary"
status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"
  mkdir -p "$corpus"
  log="$build/fuzz_$t.log"
  echo "fuzz: $t for ${seconds} s" >&2
  set +e
  started=$SECONDS
  touch "$log.start"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=1 -rss_limit_mb=4096 \
    -max_len=65536 -artifact_prefix="$build/findings/${t}-" -print_final_stats=1 \
    "$corpus" "$seeds/$t" >"$log" 2>&1
  rc=$?
  ran=$((SECONDS - started))
  set -e
  stat() { grep -o "$1" "$log" | tail -1 | grep -o '[0-9]*$' || echo "?"; }
  runs=$(stat 'stat::number_of_executed_units: *[0-9]*')
  cov=$(stat 'cov: [0-9]*')
  slowest=$(stat 'stat::slowest_unit_time_sec: *[0-9]*')
  line="$t: exit $rc, ${runs} inputs in ${ran} of ${seconds} s, coverage ${cov} edges, slowest ${slowest} s"
  # A timeout is re-run alone: on a loaded machine libFuzzer's 1 s alarm can fire on an input
  # that takes milliseconds, so the line says how long the input takes by itself.
  for art in $(find "$build/findings" -name "${t}-timeout-*" -newer "$log.start"); do
    alone=$( { TIMEFORMAT=%R; time "$build/tests/fuzz/fuzz_$t" "$art" >/dev/null 2>&1; } 2>&1)
    line="$line; timeout input $(basename "$art") takes ${alone} s alone"
  done
  echo "$line" | tee -a "$summary" >&2
  ((rc == 0)) || status=1
done
exit $status
