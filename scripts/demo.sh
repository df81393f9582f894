#!/usr/bin/env bash
# The main job on a bundled example: set-up, then plan the generated example part, print the
# summary, and write the plan's 3-D viewer and a picture of it. Outputs go to out/demo/.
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
"$bin" plan "$out/cup.ply" --delta 1mm -o "$out/plan.json" --render
"$bin" view "$out/plan.json" -o "$out/plan.html"
echo "demo: outputs in $out (plan: $out/plan.json)" >&2
echo "demo: 3-D viewer (open it in a browser, no server needed): $out/plan.html" >&2
echo "demo: picture of the plan: $out/plan.png" >&2
