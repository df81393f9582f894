#!/usr/bin/env bash
# Installs the Debian packages in scripts/packages.txt that are missing (idempotent; silent when
# everything is there), then configures and builds Sightline in Release into build/release.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mapfile -t wanted < <(grep -v '^\s*#' "$root/scripts/packages.txt" | sed '/^\s*$/d')
missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if [ "${SIGHTLINE_SKIP_BUILD:-0}" = "1" ]; then exit 0; fi
build="$root/build/release"
# The Python module needs Debian's interpreter (only /usr/bin/python3 sees Debian's numpy, scipy
# and pytest): pass it at the first configure, or to a build folder configured without it.
if [ ! -f "$build/CMakeCache.txt" ] || ! grep -q '^Python_EXECUTABLE:' "$build/CMakeCache.txt"; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
fi
cmake --build "$build" --parallel "$(nproc)" "$@"
