"""The fuzzing campaign of the readers (docs/FUZZING-READERS.md): ``fuzz_readers.py`` run on every
reader in chunks of ``--chunk`` seconds, ``--workers`` at a time, each under ``nice -n 19``, until
``--target`` inputs in total are run and every reader has had ``--rounds`` chunks, or until
``--until`` (UTC, HH:MM; tomorrow's when today's has passed) comes. The first round gives every
reader a chunk; after it, while the
total is short of the target, the next chunk goes to the reader that runs fastest, else to the one
that has had the least time. Each reader's corpus grows in ``--work/READER`` (seeded by the
committed corpus); crashes, hangs and memory are written there by libFuzzer. A line of JSON per
chunk goes to ``--log``, and a summary table is printed at the end. ``--no-coverage`` runs the
second phase: nothing instrumented (several times as many inputs a second), the corpora that the
first phase grew in ``--work`` mutated without growing.

    PYTHONPATH=python python3 tests/fuzz/campaign.py --work WORK --log campaign.jsonl \\
        --target 10000000 --until 21:30
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import re
import subprocess
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import readers  # noqa: E402

#: libFuzzer's options of every chunk: inputs of at most MAX_LEN bytes (the committed seeds are
#: replayed whole by test_corpus.py), its own wall-clock timeout and memory limit as a backstop
#: of the per-input watchdog (readers.Watchdog: 1 s of CPU, 256 MB of peak memory).
MAX_LEN = 1024
OPTIONS = [f"-max_len={MAX_LEN}", "-timeout=10", "-rss_limit_mb=2048", "-print_final_stats=1"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--work", required=True)
    p.add_argument("--log", required=True)
    p.add_argument("--target", type=int, default=10_000_000)
    p.add_argument("--until", default=None, help="UTC HH:MM: no chunk starts after it")
    p.add_argument("--chunk", type=int, default=120, help="seconds per chunk")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--readers", default=",".join(readers.READERS))
    p.add_argument("--no-coverage", action="store_true",
                   help="nothing instrumented: the corpora in --work mutated, not grown (the second phase)")
    args = p.parse_args()
    names = args.readers.split(",")
    deadline = None
    if args.until:
        h, m = map(int, args.until.split(":"))
        now = dt.datetime.now(dt.timezone.utc)
        deadline = now.replace(hour=h, minute=m, second=0, microsecond=0)
        if deadline <= now:  # a time of day already past today is tomorrow's
            deadline += dt.timedelta(days=1)
    lock = threading.Lock()
    runs = {n: 0 for n in names}
    seconds = {n: 0.0 for n in names}
    chunks = {n: 0 for n in names}
    crashes: dict[str, list[str]] = {n: [] for n in names}
    queue = list(names) * args.rounds
    busy: set[str] = set()

    def next_reader() -> str | None:
        with lock:
            if queue:
                return queue.pop(0)
            free = [n for n in names if n not in busy]
            if not free:
                return None
            total = sum(runs.values())
            if total >= args.target:
                return None
            return max(free, key=lambda n: runs[n] / max(seconds[n], 1e-9))

    def worker() -> None:
        while True:
            if deadline is not None and dt.datetime.now(dt.timezone.utc) + dt.timedelta(seconds=args.chunk) > deadline:
                return
            name = next_reader()
            if name is None:
                return
            with lock:
                busy.add(name)
            work = os.path.join(args.work, name)
            os.makedirs(work, exist_ok=True)
            phase = ["--no-coverage"] if args.no_coverage else []
            cmd = ["nice", "-n", "19", sys.executable, os.path.join(HERE, "fuzz_readers.py"), *phase, name, *OPTIONS,
                   f"-max_total_time={args.chunk}", f"-artifact_prefix={work}/", work,
                   os.path.join(readers.CORPUS, name)]
            start = time.time()
            done = subprocess.run(cmd, capture_output=True, text=True, env=os.environ)
            spent = time.time() - start
            executed = re.search(r"stat::number_of_executed_units:\s*(\d+)", done.stderr)
            count = int(executed.group(1)) if executed else 0
            failed = [line for line in done.stderr.splitlines()
                      if "ERROR: libFuzzer" in line or "Test unit written" in line or "Defect" in line]
            record = {"reader": name, "coverage": not args.no_coverage, "runs": count, "seconds": round(spent, 1), "exit": done.returncode,
                      "failures": failed, "utc": dt.datetime.now(dt.timezone.utc).strftime("%H:%M:%S")}
            if done.returncode != 0:
                record["tail"] = done.stderr.splitlines()[-40:]
            with lock:
                busy.discard(name)
                runs[name] += count
                seconds[name] += spent
                chunks[name] += 1
                crashes[name] += failed
                with open(args.log, "a", encoding="utf-8") as f:
                    f.write(json.dumps(record) + "\n")

    threads = [threading.Thread(target=worker) for _ in range(args.workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    total = sum(runs.values())
    print(f"{'reader':<12} {'inputs':>11} {'seconds':>8} {'per s':>7} {'chunks':>6}  failures")
    for n in names:
        rate = runs[n] / seconds[n] if seconds[n] else 0.0
        print(f"{n:<12} {runs[n]:>11,} {seconds[n]:>8.0f} {rate:>7.0f} {chunks[n]:>6}  {len(crashes[n])}")
    print(f"{'total':<12} {total:>11,}")
    return 0 if not any(crashes.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
