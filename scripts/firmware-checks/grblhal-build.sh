#!/bin/sh
# Builds grblHAL's Simulator with its delta kinematics, for grblhal_check.py:
#     scripts/firmware-checks/grblhal-build.sh SIMULATOR_DIR [BUILD_DIR]
# SIMULATOR_DIR: a checkout of grblHAL's Simulator with its core in src/grbl (clone it with
# --recurse-submodules). Configures with cmake, the delta kinematics on (DELTA_ROBOT=1, which
# grblHAL's config.h leaves off), and builds grblHAL_sim in BUILD_DIR (default
# SIMULATOR_DIR/build-delta). Prints the simulator's path. Exit 2 on bad arguments.
set -eu
[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: $0 SIMULATOR_DIR [BUILD_DIR]" >&2; exit 2; }
sim=$(cd "$1" && pwd)
[ -f "$sim/src/grbl/kinematics/delta.c" ] || {
    echo "$0: $sim has no src/grbl/kinematics/delta.c (the core submodule)" >&2; exit 2; }
build=${2:-$sim/build-delta}
mkdir -p "$build"
cmake -S "$sim" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS="-DDELTA_ROBOT=1" >"$build/cmake.log"
cmake --build "$build" --target grblHAL_sim -j2 >"$build/make.log" 2>&1 || { tail -20 "$build/make.log" >&2; exit 1; }
echo "$build/grblHAL_sim"
