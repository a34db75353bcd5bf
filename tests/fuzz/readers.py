"""The readers under fuzzing, one entry each: a name (the corpus directory under ``corpus/``) and
a function taking the input's bytes. Shared by the fuzzer (``fuzz_readers.py``) and the replay of
the corpus (``test_corpus.py``).

Each reader reads the bytes as a file does: through :func:`clavel._files.decode_text` (UTF-8, the
byte-order mark) and then its own parser. A reader may raise clavel's errors
(:class:`clavel.errors.ClavelError`: InputError, RobotFileError, FirmwareConfigError,
LimitError), which are its answer to bad input (exit 2 on the command line); anything else (a
RecursionError, a MemoryError, a raw ValueError of Python's: exit 3) is a defect. So are an input
that takes more than ``SECONDS`` of CPU time and one that raises the process's peak resident memory
by more than ``MEGABYTES`` (:class:`Watchdog`).
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
import warnings
from typing import Callable

#: The per-input bounds (docs/FUZZING-READERS.md).
SECONDS = 1.0
MEGABYTES = 256

CORPUS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def _text(data: bytes, name: str) -> str:
    from clavel._files import decode_text

    return decode_text(data, name)


def _robot(data: bytes) -> None:
    from clavel.robotfile import loads_robot_file

    loads_robot_file(_text(data, "robot.toml"), "robot.toml")  # told apart by content: every format


def _firmware(kind: str) -> Callable[[bytes], None]:
    def read(data: bytes) -> None:
        from clavel.robotfile import loads_robot_file

        loads_robot_file(_text(data, kind), kind, format=kind)  # forced: the format's reader, whatever the text

    return read


def _dynamics(data: bytes) -> None:
    from clavel.robotfile.dynamics import loads_dynamics

    loads_dynamics(_text(data, "dynamics.toml"), "dynamics.toml")


def _tolerances(data: bytes) -> None:
    from clavel.calibration.tolerance import loads_tolerances

    loads_tolerances(_text(data, "tolerances.toml"), "tolerances.toml")


def _motors(data: bytes) -> None:
    from clavel.motion.drives import loads_motors

    loads_motors(_text(data, "motors.toml"), "motors.toml")


def _design(data: bytes) -> None:
    from clavel.design.problem import loads_problem

    loads_problem(_text(data, "job.toml"), "job.toml")


def _identification(data: bytes) -> None:
    from clavel.motion.identify import parse_identification_csv

    parse_identification_csv(_text(data, "identify.csv"), "identify.csv")


def _gcode(data: bytes) -> None:
    from clavel.motion.sources import parse_gcode

    parse_gcode(_text(data, "job.gcode"), "job.gcode", feed=0.1)


def _waypoints(data: bytes) -> None:
    from clavel.motion.sources import parse_waypoints

    parse_waypoints(_text(data, "path.csv"), "path.csv")


# The files of the readers that take a path: in memory where the system has it.
_SCRATCH = tempfile.mkdtemp(prefix="clavel-fuzz-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None)


def _as_file(data: bytes, name: str) -> str:
    path = os.path.join(_SCRATCH, name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def _calibration(data: bytes) -> None:
    from clavel.calibration.data import read_csv

    kinds = ("positions", "probe", "distances")
    kind = kinds[data[0] % 3] if data else "positions"
    read_csv(_as_file(data[1:], "measurements.csv"), kind)


def _poses(data: bytes) -> None:
    from clavel.cli._common import _read_file

    _read_file(_as_file(data, "poses.csv"), ("x", "y", "z"))


#: name -> reader of the input's bytes.
READERS: dict[str, Callable[[bytes], None]] = {
    "robot": _robot,
    "klipper": _firmware("klipper"),
    "rrf": _firmware("rrf"),
    "fluidnc": _firmware("fluidnc"),
    "grblhal": _firmware("grblhal"),
    "dynamics": _dynamics,
    "tolerances": _tolerances,
    "motors": _motors,
    "design": _design,
    "identification": _identification,
    "gcode": _gcode,
    "waypoints": _waypoints,
    "calibration": _calibration,
    "poses": _poses,
}


def seeds(name: str) -> list[tuple[str, bytes]]:
    """The committed seed corpus of reader ``name``: (file name, bytes), by name."""
    directory = os.path.join(CORPUS, name)
    out = []
    for entry in sorted(os.listdir(directory)):
        with open(os.path.join(directory, entry), "rb") as f:
            out.append((entry, f.read()))
    return out


def warm(name: str) -> None:
    """Runs reader ``name`` once on each seed, unwatched: what it imports on its first call (yaml,
    scipy, ...) is not counted against an input's bounds."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _, data in seeds(name):
            try:
                READERS[name](data)
            except Exception:  # noqa: BLE001 - only the imports matter here
                pass


class Defect(Exception):
    """An input the readers do not answer in bounds: too slow, too much memory."""


class Watchdog:
    """The per-input bounds: CPU time (``SECONDS``; CPU, not wall, time: the machine is shared)
    and the growth of the process's peak resident memory (``MEGABYTES``) over the peak before the
    input. The peak only grows, so an input that ever exceeds it is caught by the check after it."""

    def __init__(self, seconds: float = SECONDS, megabytes: int = MEGABYTES):
        self.seconds, self.megabytes = seconds, megabytes

    def run(self, reader: Callable[[bytes], None], data: bytes) -> BaseException | None:
        """Runs ``reader(data)``: None when it returned or raised a clavel error; raises
        :class:`Defect` over a bound; returns any other exception (the caller re-raises it)."""
        from clavel.errors import ClavelError

        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
        start = time.process_time()
        outcome: BaseException | None = None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # range warnings and the like are the reader's answer too
            try:
                reader(data)
            except ClavelError:
                pass
            except Exception as e:  # noqa: BLE001 - the defect the fuzzer looks for
                outcome = e
        spent = time.process_time() - start
        grown = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
        if spent > self.seconds:
            raise Defect(f"{spent:.2f} s of CPU time for an input of {len(data)} bytes (bound {self.seconds} s)")
        if grown > self.megabytes:
            raise Defect(f"peak memory up {grown:.0f} MB for an input of {len(data)} bytes (bound {self.megabytes} MB)")
        return outcome
