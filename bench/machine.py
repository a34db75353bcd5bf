"""What every benchmark prints of the machine it ran on: the processor's name, so that a figure
is read against its own processor (speeds are compared only within one run)."""

from __future__ import annotations

import platform


def processor() -> str:
    """The processor's model name, from /proc/cpuinfo where there is one (Linux), else what the
    platform module says, else "unknown"."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"
