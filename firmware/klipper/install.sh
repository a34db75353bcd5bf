#!/bin/sh
# Installs clavel's rotary delta kinematics into a Klipper checkout:
#     firmware/klipper/install.sh KLIPPER_DIR
# after which `kinematics: clavel_rotary_delta` in printer.cfg's [printer] selects it
# (docs/FIRMWARE.md). It builds clavel's static library (cargo build -p clavel-ffi --release),
# compiles kin_clavel_rotary_delta.c against the checkout's klippy/chelper headers and links
# them into klippy/chelper/clavel/clavel_rotary_delta.so, and copies the klippy module to
# klippy/kinematics/clavel_rotary_delta.py. Running it again rebuilds and overwrites the same
# files (nothing else in the checkout is touched). Environment: CC (default gcc), CARGO
# (default cargo), CARGO_TARGET_DIR (default the repository's target/).
set -eu

usage() { echo "usage: $0 KLIPPER_DIR" >&2; exit 2; }
[ $# -eq 1 ] || usage
klipper=$1
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
chelper="$klipper/klippy/chelper"
for f in "$chelper/itersolve.h" "$chelper/trapq.h" "$chelper/compiler.h" "$klipper/klippy/kinematics"; do
    if [ ! -e "$f" ]; then
        echo "$0: $klipper is not a Klipper checkout ($f is missing)" >&2
        exit 2
    fi
done
cc=${CC:-gcc}
cargo=${CARGO:-cargo}
target=${CARGO_TARGET_DIR:-$repo/target}

echo "building clavel's static library (cargo build -p clavel-ffi --release)"
(cd "$repo" && "$cargo" build --quiet -p clavel-ffi --release)
lib="$target/release/libclavel.a"
header="$repo/crates/clavel-ffi/include/clavel.h"
for f in "$lib" "$header"; do
    [ -f "$f" ] || { echo "$0: $f was not built" >&2; exit 1; }
done

dest="$chelper/clavel"
mkdir -p "$dest"
cp "$here/kin_clavel_rotary_delta.c" "$header" "$lib" "$dest/"
# No FMA contraction, so that the angles are the Python API's bit for bit.
"$cc" -std=gnu11 -Wall -Wextra -O2 -fPIC -shared -ffp-contract=off \
    -I "$chelper" -I "$dest" -o "$dest/_temp_clavel_rotary_delta.so" \
    "$dest/kin_clavel_rotary_delta.c" "$dest/libclavel.a" -lm -lpthread -ldl
mv -f "$dest/_temp_clavel_rotary_delta.so" "$dest/clavel_rotary_delta.so"
cp "$here/clavel_rotary_delta.py" "$klipper/klippy/kinematics/clavel_rotary_delta.py"
echo "installed: $dest/clavel_rotary_delta.so, $klipper/klippy/kinematics/clavel_rotary_delta.py"
echo "select it with 'kinematics: clavel_rotary_delta' in [printer]"
