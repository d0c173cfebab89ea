#!/usr/bin/env bash
# Installs the Debian packages calbench needs (only the missing ones), builds it, and then either
# runs the main job or the test suite.
#   bash cmake/bootstrap.sh reproduce [calbench reproduce options]
#   bash cmake/bootstrap.sh test [ctest options]
#   bash cmake/bootstrap.sh build
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-build}
shift || true

mapfile -t wanted < <(grep -vE '^\s*(#|$)' cmake/debian-packages.txt)
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
cmake --preset release -G Ninja
cmake --build --preset release -j "$jobs"

case "$mode" in
  build) ;;
  reproduce) exec build/release/bench/calbench reproduce "$@" ;;
  test) exec ctest --preset release -j "$jobs" "$@" ;;
  *) echo "bootstrap: unknown mode '$mode' (expected build, reproduce or test)" >&2; exit 2 ;;
esac
