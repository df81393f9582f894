#!/usr/bin/env bash
# The main job on a bundled example: set-up, then plan the generated example part and print the
# summary. Outputs go to out/demo/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" --target sightline
bin="$root/build/release/apps/sightline/sightline"
out="$root/out/demo"
mkdir -p "$out"
"$bin" example --shape cup -o "$out/cup.ply"
"$bin" inspect "$out/cup.ply"
"$bin" sample "$out/cup.ply" --delta 1mm -o "$out/points.ply"
"$bin" simulate "$out/cup.ply" --views "$root/data/examples/cup_views.json" --delta 1mm
"$bin" plan "$out/cup.ply" --delta 1mm -o "$out/plan.json"
echo "demo: outputs in $out (plan: $out/plan.json)" >&2
