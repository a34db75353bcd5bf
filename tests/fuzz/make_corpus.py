"""Writes the seed corpus ``tests/fuzz/corpus/READER/`` (committed; run again after changing it):
the project's example files for each reader, and every hostile file of the issue that found the
readers' defects, at the size the issue gave (up to about 1 MB; the larger ones, a 10 MB string,
100 MB CSVs and ``/dev/zero``, are made by ``test_corpus.py`` at run time). The inputs the
campaign found defects with are kept beside them as ``found-*`` (added by hand, never removed here).

    PYTHONPATH=python python3 tests/fuzz/make_corpus.py
"""

from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import readers  # noqa: E402

import clavel  # noqa: E402
from clavel.firmware import rrf  # noqa: E402


def example(*parts: str) -> bytes:
    with open(os.path.join(ROOT, *parts), "rb") as f:
        return f.read()


ROBOT = example("examples", "default.toml")
KLIPPER = example("examples", "klipper-printer.cfg")
FLUIDNC = example("examples", "fluidnc-config.yaml")
GRBLHAL = example("examples", "grblhal-settings.txt")
RRF = rrf.to_rrf(clavel.preset("default"), 250.0).encode()
DYNAMICS = example("python", "clavel", "presets", "dynamics", "default.toml")
TOLERANCES = (b'units = { length = "mm", angle = "deg" }\ndistribution = "normal"\n\n[tolerances]\n'
              b'upper_arm = 0.05\nforearm = 0.1\nshoulder_offset = [0.1, 0.1, 0.05]\nzero_offset = 0.02\n\n'
              b'[tolerances.legs.2]\nforearm = 0.2\n')
MOTORS = example("examples", "motors.toml")
DESIGN = example("examples", "design-printer.toml")
DEEP = b"x = " + b"[" * 100_000 + b"\n"
DIGITS = b"9" * 5000
ARABIC_641 = "$\u0666\u0664\u0661=300.000\n".encode()  # $641 in Arabic-Indic digits

CORPUS: dict[str, dict[str, bytes]] = {
    "robot": {
        "default.toml": ROBOT, "industrial.toml": example("examples", "industrial.toml"),
        "as-built.toml": example("examples", "as-built.toml"), "printer.cfg": KLIPPER, "config.yaml": FLUIDNC,
        "grblhal.txt": GRBLHAL, "config.g": RRF, "with-dynamics.toml": ROBOT + b"\n" + DYNAMICS,
        "issue-100000-blank-lines.toml": ROBOT + b"\n" * 100_000,
        "issue-klipper-50000-blank-lines.cfg": KLIPPER + b"\n" * 50_000,
        "issue-kinematics-27-newlines.yaml": b"kinematics:" + b"\n" * 27 + b"x: 1",
        "issue-dotted-key-50000-parts.toml": ROBOT + b"\n" + b"a." * 49_999 + b"a = 1\n",
        "issue-header-50000-parts.toml": ROBOT + b"\n[" + b"a." * 49_999 + b"a]\n",
        "issue-5000-digits.toml": ROBOT.replace(b"forearm = ", b"forearm = " + DIGITS + b" # ", 1),
        "issue-deep-brackets.toml": DEEP,
        "issue-truncated-printer.cfg": KLIPPER[:KLIPPER.index(b"[printer]")] if b"[printer]" in KLIPPER
        else KLIPPER[:len(KLIPPER) // 2],
        "issue-arabic-indic-641.txt": GRBLHAL.replace(b"$641=300.000\n", ARABIC_641),
        "issue-long-string.toml": ROBOT + b'\nname2 = "' + b"a" * 70_000 + b'"\n',
    },
    "klipper": {"printer.cfg": KLIPPER, "issue-50000-blank-lines.cfg": KLIPPER + b"\n" * 50_000,
                "issue-truncated.cfg": KLIPPER[:len(KLIPPER) // 3]},
    "rrf": {"config.g": RRF, "issue-100000-blank-lines.g": RRF + b"\n" * 100_000,
            "issue-5000-digits.g": RRF.replace(b" R", b" R" + DIGITS, 1)},
    "fluidnc": {"config.yaml": FLUIDNC, "issue-kinematics-27-newlines.yaml": b"kinematics:" + b"\n" * 27 + b"x: 1",
                "issue-600-levels.yaml": b"kinematics:\n  parallel_delta:\n" + b"".join(
                    b"  " * (i + 2) + b"a:\n" for i in range(600)),
                "issue-600-flow-levels.yaml": b"kinematics: " + b"[" * 600 + b"\n",
                "issue-yaml-error.yaml": b"kinematics:\n  parallel_delta: [\n    crank_mm: 70\n"},
    "grblhal": {"settings.txt": GRBLHAL, "issue-arabic-indic-641.txt": GRBLHAL.replace(b"$641=300.000\n", ARABIC_641),
                "issue-5000-digits.txt": GRBLHAL.replace(b"$641=300.000", b"$641=" + DIGITS, 1),
                "issue-5000-digit-setting.txt": GRBLHAL + b"$" + DIGITS + b"=1\n",
                "issue-spaces.txt": b"$641=" + b" " * 60_000 + b"x\n"},
    "dynamics": {"default.toml": DYNAMICS, "issue-deep-brackets.toml": DEEP,
                 "issue-5000-digits.toml": DYNAMICS.replace(b"platform_mass = ", b"platform_mass = " + DIGITS + b" #", 1),
                 "issue-400-digit-integer.toml": DYNAMICS.replace(b"platform_mass = ",
                                                                  b"platform_mass = " + b"9" * 400 + b" #", 1)},
    "tolerances": {"tolerances.toml": TOLERANCES, "issue-deep-brackets.toml": DEEP,
                   "issue-5000-digits.toml": TOLERANCES.replace(b"forearm = 0.1", b"forearm = " + DIGITS, 1)},
    "motors": {"motors.toml": MOTORS, "issue-deep-brackets.toml": DEEP,
               "issue-dotted-key-50000-parts.toml": MOTORS + b"\n" + b"a." * 49_999 + b"a = 1\n",
               "issue-100000-blank-lines.toml": MOTORS + b"\n" * 100_000,
               "issue-5000-digits.toml": MOTORS + b"\nx = " + DIGITS + b"\n"},
    "design": {"design-printer.toml": DESIGN, "design-pick-place.toml": example("examples", "design-pick-place.toml"),
               "issue-deep-brackets.toml": DEEP,
               "issue-dotted-key-50000-parts.toml": DESIGN + b"\n" + b"a." * 49_999 + b"a = 1\n",
               "issue-header-50000-parts.toml": DESIGN + b"\n[" + b"a." * 49_999 + b"a]\n",
               "issue-100000-blank-lines.toml": DESIGN + b"\n" * 100_000,
               "issue-5000-digits.toml": DESIGN + b"\nx = " + DIGITS + b"\n"},
    "identification": {"identify-industrial-head.csv": b"".join(
                           example("examples", "motion", "identify-industrial.csv").splitlines(True)[:40]),
                       "issue-100000-blank-lines.csv": b"".join(
                           example("examples", "motion", "identify-industrial.csv").splitlines(True)[:5])
                       + b"\n" * 100_000,
                       "issue-long-field.csv": b"t,theta_1\n\"" + b"a" * 200_000 + b"\"\n",
                       "issue-5000-digits.csv": b"".join(
                           example("examples", "motion", "identify-industrial.csv").splitlines(True)[:4])
                       + b"0," + DIGITS + b"\n"},
    "gcode": {"pick-place.gcode": example("examples", "motion", "pick-place.gcode"),
              "issue-200000-parentheses.gcode": b"G1 X1 F600 " + b"(" * 200_000 + b"\n",
              "issue-slow-feed.gcode": b"G1 X10 F0.0001\n", "issue-long-dwell.gcode": b"G4 P1e7\nG1 X1 F600\n"},
    "waypoints": {"square.csv": example("examples", "motion", "square.csv")},
    "calibration": {
        "positions.csv": b"\x00# tracker\ntheta1_1_deg,theta1_2_deg,theta1_3_deg,x_mm,y_mm,z_mm\n"
                         b"0,0,0,0,0,-850\n10,0,0,12.5,3.1,-845\n",
        "probe.csv": b"\x01x_mm,y_mm,z_mm\n0,0,-850\n100,0,-850.1\n",
        "distances.csv": b"\x02x1_mm,y1_mm,z1_mm,x2_mm,y2_mm,z2_mm,distance_mm\n0,0,-800,50,0,-800,50.02\n",
        "issue-inf.csv": b"\x01x_mm,y_mm,z_mm\n0,0,-850\n1e999,0,-850\n",
        "issue-zero-distance.csv": b"\x02x1_mm,y1_mm,z1_mm,x2_mm,y2_mm,z2_mm,distance_mm\n0,0,-800,50,0,-800,0\n",
    },
    "poses": {"poses.csv": example("examples", "poses.csv")},
}


def main() -> None:
    assert set(CORPUS) == set(readers.READERS), set(readers.READERS) ^ set(CORPUS)
    for name, files in CORPUS.items():
        directory = os.path.join(readers.CORPUS, name)
        os.makedirs(directory, exist_ok=True)
        for entry in os.listdir(directory):  # the fuzzer's findings (found-*) stay: they are not made here
            if not entry.startswith("found-"):
                os.remove(os.path.join(directory, entry))
        for file_name, data in files.items():
            with open(os.path.join(directory, file_name), "wb") as f:
                f.write(data)
    print(sum(map(len, CORPUS.values())), "files in", readers.CORPUS)


if __name__ == "__main__":
    main()
