"""Coverage-guided fuzzing of clavel's file readers with atheris (docs/FUZZING-READERS.md).

    python3 tests/fuzz/fuzz_readers.py [--no-coverage] READER [libFuzzer options] [CORPUS_DIR ...]

READER is one of :data:`readers.READERS` (robot, klipper, rrf, fluidnc, grblhal, dynamics,
tolerances, gcode, waypoints, calibration, poses). Without a corpus directory the committed seed
corpus ``tests/fuzz/corpus/READER`` is used (read only: pass a scratch directory first to keep
what the fuzzer finds, ``-runs=N`` to stop after N inputs). Each input runs under
:class:`readers.Watchdog`: a clavel error is the reader's answer; any other exception, more than
1 s of CPU time or 256 MB more peak memory is a crash, with the input written by libFuzzer
(``crash-...``). clavel's reading modules are instrumented (the parsers under them are not: speed).
"""

from __future__ import annotations

import os
import sys
import tempfile

import atheris

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

# clavel's reading modules only: the model they build and the parsers below them (tomllib, yaml,
# configparser, csv) are run, not instrumented, which keeps the campaign fast.
_READING = ["clavel._files", "clavel.limits", "clavel.robotfile", "clavel.firmware", "clavel.motion.sources",
            "clavel.calibration.data", "clavel.calibration.tolerance", "clavel.cli._common", "readers"]
# --no-coverage (before READER's options): nothing instrumented, several times as many inputs a
# second; libFuzzer then mutates the corpus it is given without growing it (the campaign's second
# phase, on the corpus the coverage-guided first phase grew).
_COVERAGE = "--no-coverage" not in sys.argv
if not _COVERAGE:
    sys.argv.remove("--no-coverage")
with atheris.instrument_imports(include=_READING if _COVERAGE else ["readers-none"]):
    import clavel  # noqa: F401
    import clavel.calibration.data  # noqa: F401
    import clavel.calibration.tolerance  # noqa: F401
    import clavel.cli._common  # noqa: F401
    import clavel.motion.sources  # noqa: F401
    import readers


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in readers.READERS:
        sys.exit(f"usage: {sys.argv[0]} READER [libFuzzer options] [CORPUS_DIR ...]; "
                 f"READER is one of {', '.join(readers.READERS)}")
    name = sys.argv[1]
    reader = readers.READERS[name]
    watchdog = readers.Watchdog()
    readers.warm(name)

    def one_input(data: bytes) -> None:
        error = watchdog.run(reader, data)
        if error is not None:
            raise error

    args = [sys.argv[0]] + sys.argv[2:]
    if not any(not a.startswith("-") for a in sys.argv[2:]):  # new inputs go to the first directory
        args += [tempfile.mkdtemp(prefix=f"clavel-fuzz-{name}-"), os.path.join(readers.CORPUS, name)]
    atheris.Setup(args, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
