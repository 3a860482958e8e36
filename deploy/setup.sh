#!/usr/bin/env bash
# Installs the Debian packages trajswarm needs (only those missing) and builds into build/.
# Usage: deploy/setup.sh            (Release build in build/, every target)
#        BUILD_DIR=dir deploy/setup.sh
#        BUILD_TARGETS="trajswarm" deploy/setup.sh   (only those targets; the demo does this)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"

mapfile -t wanted < <(grep -Ev '^\s*(#|$)' "$root/deploy/packages.txt")
missing=()
for pkg in "${wanted[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done
if ((${#missing[@]})); then
    echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
    sudo_cmd=()
    [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
        "${missing[@]}"
else
    echo "setup: all ${#wanted[@]} packages present"
fi

cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" >/dev/null
if [ -n "${BUILD_TARGETS:-}" ]; then
    read -r -a targets <<<"$BUILD_TARGETS"
    cmake --build "$build_dir" -j"${JOBS:-2}" --target "${targets[@]}"
    echo "setup: built ${targets[*]} into $build_dir"
else
    cmake --build "$build_dir" -j"${JOBS:-2}"
    echo "setup: built into $build_dir"
fi
