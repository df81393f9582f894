#!/usr/bin/env bash
# The whole C++ test suite under AddressSanitizer + UndefinedBehaviorSanitizer (g++ 12), in
# build/asan (preset "asan"). Usage: bash scripts/sanitize.sh [ctest args...]
# The Python tests are excluded (an ASan runtime cannot be loaded into Debian's python3 without
# LD_PRELOAD); TBB, Embree, OCCT and Open3D are not instrumented, so reports come from Sightline's
# own code. Leak checking is on. Any report fails the run (halt_on_error).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SIGHTLINE_SKIP_BUILD=1 "$root/scripts/setup.sh"
build="$root/build/asan"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake --preset asan -S "$root" >/dev/null
fi
cmake --build "$build" --parallel "$(nproc)"
cd "$build"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
ctest --output-on-failure --parallel "$(nproc)" --timeout 1800 -E '^python\.' "$@"
