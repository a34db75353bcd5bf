#!/bin/sh
# The code size of the C library on a Cortex-M4F (thumbv7em-none-eabihf, panic = abort: the
# target's default), as a firmware links it: the static library built for the target, then
# linked by the toolchain's own lld with --gc-sections, keeping
#   all             every function of the header;
#   leg_angle_f32   only the f32 per-leg path a stepper callback needs;
#   leg_angle_f32+  the same with the f32 constructors (they validate in f64: soft-float here);
#   leg_angle_f64   the f64 per-leg path with its constructors (soft-float throughout);
#   ik_fk_f32       the f32 inverse and direct kinematics with the from-legs constructor;
# printed with arm-none-eabi-size, llvm-size or size, whichever is installed.
#
#   crates/clavel-ffi/embedded-size.sh        (from the repository root)
#
# Skips, with a message and exit 0, when the target or a size tool is not installed.
set -eu
cd "$(dirname "$0")/../.."
TARGET=thumbv7em-none-eabihf
if ! rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
    echo "embedded-size: skipped, the target $TARGET is not installed (rustup target add $TARGET)"
    exit 0
fi
SIZE=""
for tool in arm-none-eabi-size llvm-size size; do
    if command -v "$tool" >/dev/null 2>&1; then SIZE=$tool; break; fi
done
LLD=$(find "$(rustc --print sysroot)" -name rust-lld -type f 2>/dev/null | head -n 1)
if [ -z "$SIZE" ] || [ -z "$LLD" ]; then
    echo "embedded-size: skipped, no size tool (arm-none-eabi-size, llvm-size, size) or no rust-lld"
    exit 0
fi
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
# A build that fails is a failure (exit 1), not a size of an older library.
if ! cargo build -q -p clavel-ffi --target "$TARGET" --release 2>"$OUT/build.log"; then
    grep -v "dropping unsupported crate type" "$OUT/build.log" >&2 || true
    echo "embedded-size: the build for $TARGET failed" >&2
    exit 1
fi
grep -v "dropping unsupported crate type" "$OUT/build.log" >&2 || true
LIB="target/$TARGET/release/libclavel.a"
ALL=$(grep -oE 'clavel_[a-z0-9_]+\(' crates/clavel-ffi/include/clavel.h | tr -d '(' | sort -u)

# link NAME SYMBOL...: an image keeping these functions (and what they call).
link() {
    name=$1
    shift
    first=$1
    undef=""
    for s in "$@"; do undef="$undef -u $s"; done
    # shellcheck disable=SC2086
    "$LLD" -flavor gnu --gc-sections --entry="$first" $undef -o "$OUT/$name.elf" "$LIB"
    "$SIZE" "$OUT/$name.elf" | awk -v n="$name" 'NR == 2 { printf "%-16s text %7d  data %5d  bss %5d bytes\n", n, $1, $2, $3 }'
}

echo "$(rustc --version), $TARGET, release profile, linked with --gc-sections ($SIZE):"
# shellcheck disable=SC2086
link all $ALL
link leg_angle_f32 clavel_leg_angle_f32
link leg_angle_f32+ clavel_paper_robot_f32 clavel_robot_from_legs_f32 clavel_leg_angle_f32
link leg_angle_f64 clavel_paper_robot_f64 clavel_robot_from_legs_f64 clavel_leg_angle_f64
link ik_fk_f32 clavel_robot_from_legs_f32 clavel_ik_f32 clavel_fk_f32
