#!/bin/sh
# clavel_rotary_delta against Klipper's stock rotary_delta, in Klipper's batch mode (no printer,
# no MCU: klippy writes the MCU's commands to a file and parsedump.py decodes them):
#     firmware/klipper/compare_with_klipper.sh KLIPPER_DIR [WORK_DIR]
# on the example printer (examples/klipper-printer.cfg, with pins of Klipper's linux-process
# MCU). It shows that
#   1. with the module's own options unset, its decoded step streams equal stock's (the same
#      steps in the same directions, times within Klipper's 25 us step-compression tolerance);
#   2. with the certified envelope (clavel workspace --envelope), the same moves, all inside it,
#      are planned exactly as stock plans them;
#   3. a move stock accepts past the certified envelope is refused (with its error; the steps
#      up to where klippy stops are stock's of the job without that move);
#   4. with max_joint_velocity / max_joint_accel the moves are slowed (a longer print time) and
#      no arm turns faster than max_joint_velocity after homing, measured on its decoded steps;
#   5. with Klipper's input shaper (which calls the kinematics at shaped positions) and the
#      envelope, the step streams still equal stock's.
# Not run in CI: it needs a Klipper checkout (docs/FIRMWARE.md). Environment: KLIPPY_PYTHON
# (a Python with Klipper's requirements, default python3), CLAVEL_PYTHON (a Python that imports
# clavel, default python3 with the repository's python/ on PYTHONPATH), ENVELOPE (a ready
# envelope .json of the example printer, to skip computing it, about 30 s of CPU).
# Builds the linux-process MCU's dictionary in WORK_DIR (default a new temporary directory),
# installs the module with install.sh, and leaves the runs' files in WORK_DIR. Exit 0 when
# every check holds, 1 when one fails, 2 on bad arguments.
set -eu

[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: $0 KLIPPER_DIR [WORK_DIR]" >&2; exit 2; }
klipper=$(cd "$1" && pwd)
[ -f "$klipper/klippy/klippy.py" ] || { echo "$0: $klipper is not a Klipper checkout" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
work=${2:-$(mktemp -d)}
mkdir -p "$work"
work=$(cd "$work" && pwd)
kpy=${KLIPPY_PYTHON:-python3}
cpy=${CLAVEL_PYTHON:-python3}
export PYTHONPATH="$repo/python${PYTHONPATH:+:$PYTHONPATH}"
echo "work directory: $work"

# The linux-process MCU's dictionary, built outside the checkout's own .config and out/.
dict="$work/out/klipper.dict"
if [ ! -f "$dict" ]; then
    cp "$klipper/test/configs/linuxprocess.config" "$work/linux.config"
    make -C "$klipper" -s KCONFIG_CONFIG="$work/linux.config" OUT="$work/out/" olddefconfig >/dev/null
    make -C "$klipper" -s KCONFIG_CONFIG="$work/linux.config" OUT="$work/out/" -j2 >"$work/make.log" 2>&1 \
        || { cat "$work/make.log" >&2; exit 1; }
fi
clock=$("$kpy" -c "import json,sys; print(json.load(open(sys.argv[1]))['config']['CLOCK_FREQ'])" "$dict")

sh "$here/install.sh" "$klipper"

if [ -n "${ENVELOPE:-}" ]; then
    cp "$ENVELOPE" "$work/envelope.json"
elif [ ! -f "$work/envelope.json" ]; then
    echo "computing the certified envelope of examples/klipper-printer.cfg"
    "$cpy" -m clavel workspace --robot "$repo/examples/klipper-printer.cfg" --envelope "$work/envelope.json" \
        >"$work/workspace.txt"
fi

# The example printer's kinematic settings, with steppers and an MCU.
printer_cfg() { # kinematics, extra lines ([printer] options, then other sections)
    cat <<EOF
[mcu]
serial: /tmp/klipper_host_mcu

[printer]
kinematics: $1
max_velocity: 300
max_accel: 3000
max_z_velocity: 50
shoulder_radius: 33.900
shoulder_height: 412.900
$2
EOF
    n=0
    for s in a b c; do
        cat <<EOF

[stepper_$s]
step_pin: gpio$n
dir_pin: gpio$((n + 1))
enable_pin: !gpio$((n + 2))
endstop_pin: ^gpio$((n + 3))
microsteps: 16
gear_ratio: 107.000:16, 60:16
homing_speed: 50
EOF
        [ $s = a ] && printf 'position_endstop: 252\nupper_arm_length: 170.000\nlower_arm_length: 320.000\n'
        n=$((n + 4))
    done
}
printer_cfg rotary_delta "" >"$work/stock.cfg"
printer_cfg clavel_rotary_delta "" >"$work/clavel.cfg"
printer_cfg clavel_rotary_delta "clavel_envelope: $work/envelope.json" >"$work/clavel-envelope.cfg"
shaper="
[input_shaper]
shaper_type: mzv
shaper_freq_x: 40
shaper_freq_y: 40"
printer_cfg rotary_delta "$shaper" >"$work/stock-shaper.cfg"
printer_cfg clavel_rotary_delta "clavel_envelope: $work/envelope.json
$shaper" >"$work/clavel-shaper.cfg"
printer_cfg clavel_rotary_delta "max_joint_velocity: 0.2
max_joint_accel: 20" >"$work/clavel-joints.cfg"

# Moves inside the certified envelope (home, down the axis, then about the workspace). Each job
# ends with M400 and a dwell, so that its last steps are written before klippy exits (without
# them a batch run under load once ended its output file early).
cat >"$work/inside.gcode" <<'EOF'
G28
G1 Z150 F3000
G1 X50 Y20 F6000
G1 X-40 Y-30 Z120
G1 X0 Y60 Z170
G1 X30 Y-50 Z100
G1 X120 Y80 Z60
G1 X-150 Y0 Z40 F9000
G1 X0 Y-170 Z90
G1 X0 Y0 Z150
M400
G4 P1000
EOF
# A move stock accepts (within its radius 203.9 mm, above minimum_z_position 0) that leaves the
# certified envelope (125 mm wide at the bed), and the same job without it. Klipper reports the
# refused move's error and ends the batch run with an error status, the commands it had read by
# then partly run: its steps are the first of stock's steps of the job without that move. M400
# before the move makes the planner's flush, and so the print times, the same with and without it.
cat >"$work/outside.gcode" <<'EOF'
G28
G1 Z100 F3000
G1 X50 Y20 F6000
M400
G1 X180 Y0 Z5
G1 X-40 Y-30 Z60
M400
G4 P1000
EOF
grep -v '^G1 X180' "$work/outside.gcode" >"$work/outside-skipped.gcode"

run() { # name config gcode [fails: klippy is expected to end with an error status]
    if (cd "$klipper" && "$kpy" klippy/klippy.py "$work/$2" -i "$work/$3" -o "$work/$1.serial" -d "$dict" \
        -l "$work/$1.log"); then
        [ $# -lt 4 ] || { echo "klippy did not stop on $1 (log: $work/$1.log)" >&2; exit 1; }
    else
        [ $# -ge 4 ] || { echo "klippy failed on $1 (log: $work/$1.log)" >&2; exit 1; }
    fi
    (cd "$klipper" && "$kpy" klippy/parsedump.py "$dict" "$work/$1.serial") >"$work/$1.txt"
}
print_time() { sed -n 's/.*Exiting (print time \([0-9.]*\)s).*/\1/p' "$work/$1.log" | tail -1; }

status=0
check() { # description, command...
    desc=$1
    shift
    if "$@"; then echo "PASS: $desc"; else echo "FAIL: $desc"; status=1; fi
}
compare() { "$kpy" "$here/compare_steps.py" "$clock" "$work/$1.txt" "$work/$2.txt" ${3:-}; }

run stock stock.cfg inside.gcode
run clavel clavel.cfg inside.gcode
run clavel-envelope clavel-envelope.cfg inside.gcode
run stock-outside stock.cfg outside.gcode
run stock-outside-skipped stock.cfg outside-skipped.gcode
run clavel-outside clavel-envelope.cfg outside.gcode fails
run clavel-joints clavel-joints.cfg inside.gcode
run stock-shaper stock-shaper.cfg inside.gcode
run clavel-shaper clavel-shaper.cfg inside.gcode

echo "== 1. no options of its own: clavel_rotary_delta vs rotary_delta"
check "step streams equal stock's" compare stock clavel
echo "== 2. with the certified envelope, moves inside it"
check "step streams equal stock's" compare stock clavel-envelope
echo "== 3. a move past the certified envelope"
check "stock accepts it" sh -c "! grep -q 'Move' '$work/stock-outside.log'"
grep -h "certified envelope" "$work/clavel-outside.log" | head -1 || true
check "clavel_rotary_delta refuses it" grep -q "leaves clavel's certified envelope" "$work/clavel-outside.log"
check "its steps are stock's of the job without that move" compare stock-outside-skipped clavel-outside --prefix
echo "== 4. joint rate and acceleration limits (0.2 rad/s, 20 rad/s^2)"
t_stock=$(print_time stock)
t_joints=$(print_time clavel-joints)
echo "print time: stock ${t_stock} s, clavel_rotary_delta with joint limits ${t_joints} s"
check "the moves are slowed" "$kpy" -c "import sys; sys.exit(not float(sys.argv[2]) > float(sys.argv[1]))" \
    "$t_stock" "$t_joints"
# The arms' step distance (rad): 2 pi / (200 full steps x 16 microsteps x the gear ratio).
step_dist=$("$kpy" -c "import math; print(2 * math.pi / (200 * 16 * (107 / 16) * (60 / 16)))")
check "no arm turns faster than 0.2 rad/s after homing (from its steps)" \
    compare stock clavel-joints "--max-rate 0.2 --step-dist $step_dist"
echo "== 5. with Klipper's input shaper (MZV, 40 Hz: the callback at shaped positions)"
check "step streams equal stock's" compare stock-shaper clavel-shaper
[ $status -eq 0 ] && echo "every check holds" || echo "some check FAILED"
exit $status
