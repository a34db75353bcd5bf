#!/bin/sh
# clavel against Klipper's own code, in Klipper's batch mode: firmware/klipper/compare_with_klipper.sh
# (the Klipper module's step streams against stock rotary_delta's, docs/FIRMWARE.md), run from here
# beside the other firmwares' checks:
#     scripts/firmware-checks/klipper-check.sh KLIPPER_DIR [WORK_DIR]
# Klipper's chelper and trilateration against --convention klipper are checked by the test suite
# (tests/test_pose_conventions.py, tests/firmware/test_firmware_warnings.py) from their source.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
exec sh "$here/../../firmware/klipper/compare_with_klipper.sh" "$@"
