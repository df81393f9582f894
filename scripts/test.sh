#!/usr/bin/env bash
# The test command: set-up (packages + Release build), then every test through ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
cd "$root/build/release"
ctest --output-on-failure --parallel "$(nproc)" --timeout 900
