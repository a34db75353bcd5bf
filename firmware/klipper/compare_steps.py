#!/usr/bin/env python3
"""Compare the step streams of two Klipper batch runs, as ``klippy/parsedump.py`` decodes them.

Usage: ``compare_steps.py CLOCK_FREQ A.txt B.txt [--tolerance-us 25] [--prefix]
[--max-rate RAD_PER_S --step-dist RAD]``

Each stepper's steps are expanded from its ``queue_step`` messages (``interval``, ``count``,
``add``: the first step ``interval`` ticks after the last one, each next one ``add`` ticks
further apart than the one before), with ``set_next_step_dir`` giving each step's direction and
``reset_step_clock`` the clock the next interval counts from. The two runs agree when every
stepper has the same number of steps, in the same directions, and every step time differs by at
most the tolerance (Klipper's step compression allows 25 us by default); with ``--prefix``, when
B's steps are A's first ones (a run that stopped early). With ``--max-rate``, also that B's
steppers never turn faster than that after homing (each stepper's first three changes of
direction: the approach, the retract, the second approach):
the average rate over every 32 steps in one direction, 32 step distances over their time, is at
most the limit plus 1% (the step times' 25 us tolerance over such a window). Prints a summary per
stepper; exit 0 when they agree, 1 when not, 2 on bad input. Only the standard library: it runs
under Klipper's own Python.
"""

from __future__ import annotations

import argparse
import re
import sys

_FIELD = re.compile(r"(\w+)=(\S+)")


def steps(path: str) -> dict[int, list[tuple[int, int]]]:
    """Per stepper oid, its steps as (clock, direction), in order."""
    out: dict[int, list[tuple[int, int]]] = {}
    clock: dict[int, int] = {}
    direction: dict[int, int] = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            name = line.split(" ", 1)[0]
            if name not in ("queue_step", "set_next_step_dir", "reset_step_clock", "config_stepper"):
                continue
            fields = {k: int(v) for k, v in _FIELD.findall(line) if re.fullmatch(r"-?\d+", v)}
            oid = fields["oid"]
            if name == "config_stepper":
                out.setdefault(oid, [])
            elif name == "set_next_step_dir":
                direction[oid] = fields["dir"]
            elif name == "reset_step_clock":
                clock[oid] = fields["clock"]
            else:
                t, step, add = clock.get(oid, 0), fields["interval"], fields["add"]
                for _ in range(fields["count"]):
                    t += step
                    out.setdefault(oid, []).append((t, direction.get(oid, 0)))
                    step += add
                clock[oid] = t
    return out


def compare(a: dict[int, list[tuple[int, int]]], b: dict[int, list[tuple[int, int]]], tolerance_ticks: float,
            clock_freq: float, prefix: bool = False) -> tuple[bool, list[str]]:
    """Whether the runs agree (``prefix``: B's steps are A's first ones), and one line per stepper."""
    ok = sorted(a) == sorted(b)
    lines = [] if ok else [f"steppers differ: {sorted(a)} vs {sorted(b)}"]
    for oid in sorted(set(a) & set(b)):
        sa, sb = a[oid], b[oid]
        if prefix:
            sa = sa[:len(sb)]
        same_dirs = len(sa) == len(sb) and all(x[1] == y[1] for x, y in zip(sa, sb))
        worst = max((abs(x[0] - y[0]) for x, y in zip(sa, sb)), default=0)
        good = same_dirs and worst <= tolerance_ticks
        ok &= good
        lines.append(f"oid {oid}: {len(sa)} vs {len(sb)} steps, directions {'equal' if same_dirs else 'DIFFER'}, "
                     f"largest time difference {worst} ticks = {worst / clock_freq * 1e6:.3f} us "
                     f"({'ok' if good else 'MISMATCH'})")
    return ok, lines


#: Klipper's homing of a rotary delta turns each arm three times: up to the endstop, back down
#: by homing_retract_dist, up again at second_homing_speed, and the next move turns it once more.
HOMING_TURNS = 3


def largest_rate(steps: list[tuple[int, int]], step_dist: float, clock_freq: float, window: int = 32,
                 after_turns: int = HOMING_TURNS) -> float:
    """The largest average rate (step_dist units per second) over ``window`` consecutive steps in
    one direction, after the stepper's first ``after_turns`` changes of direction (homing)."""
    turns = [k for k in range(1, len(steps)) if steps[k][1] != steps[k - 1][1]]
    first = turns[after_turns - 1] if len(turns) >= after_turns else len(steps)
    best = 0.0
    run = 0
    for k in range(first, len(steps)):
        run = run + 1 if k > first and steps[k][1] == steps[k - 1][1] else 1
        if run > window:
            dt = (steps[k][0] - steps[k - window][0]) / clock_freq
            best = max(best, window * step_dist / dt)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("clock_freq", type=float, help="the MCU's CLOCK_FREQ (Hz), from its dictionary")
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--tolerance-us", type=float, default=25.0)
    parser.add_argument("--prefix", action="store_true", help="B's steps are the first of A's")
    parser.add_argument("--max-rate", type=float, help="B's steppers' rate limit after homing (per second)")
    parser.add_argument("--step-dist", type=float, help="the steppers' step distance (with --max-rate)")
    args = parser.parse_args(argv)
    if not args.clock_freq > 0:
        print("clock_freq must be > 0", file=sys.stderr)
        return 2
    try:
        a, b = steps(args.a), steps(args.b)
    except (OSError, KeyError, ValueError) as e:
        print(f"cannot read the step streams: {e}", file=sys.stderr)
        return 2
    ok, lines = compare(a, b, args.tolerance_us * 1e-6 * args.clock_freq, args.clock_freq, args.prefix)
    if args.max_rate is not None:
        if not (args.step_dist and args.step_dist > 0 and args.max_rate > 0):
            print("--max-rate needs --step-dist, both > 0", file=sys.stderr)
            return 2
        ok = True  # the rate check replaces the comparison
        lines = []
        for oid in sorted(b):
            rate = largest_rate(b[oid], args.step_dist, args.clock_freq)
            good = rate <= args.max_rate * 1.01
            ok &= good
            lines.append(f"oid {oid}: largest rate after homing {rate:.4f} (limit {args.max_rate:g}; "
                         f"{'ok' if good else 'EXCEEDED'}); A's: {largest_rate(a[oid], args.step_dist, args.clock_freq):.4f}")
    print("\n".join(lines))
    if args.max_rate is None:
        print("step streams agree" if ok else "step streams DIFFER")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
