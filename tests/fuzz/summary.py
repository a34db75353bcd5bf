"""The results of a campaign (docs/FUZZING-READERS.md) as a Markdown table: per reader, the
inputs run with coverage (first phase) and without (second phase), the CPU-bound chunks and the
failures, from the JSON lines that campaign.py writes (one or more ``--log`` files).

    python3 tests/fuzz/summary.py campaign.jsonl [more.jsonl ...]
"""

from __future__ import annotations

import json
import sys


def main() -> int:
    rows: dict[str, dict[str, float]] = {}
    failures: list[str] = []
    for path in sys.argv[1:]:
        with open(path, encoding="utf-8") as f:
            for line in f:
                r = json.loads(line)
                row = rows.setdefault(r["reader"], {"coverage": 0, "mutation": 0, "seconds": 0, "chunks": 0})
                row["coverage" if r.get("coverage", True) else "mutation"] += r["runs"]
                row["seconds"] += r["seconds"]
                row["chunks"] += 1
                failures += [f"{r['reader']} ({r['utc']} UTC): {x.rsplit('/', 1)[-1]}" for x in r["failures"]
                             if "Test unit written" in x]  # the artifact's name, not where it was written
    total = {k: sum(r[k] for r in rows.values()) for k in ("coverage", "mutation", "seconds", "chunks")}
    print("| reader | inputs, coverage-guided | inputs, mutation only | total | chunks | wall seconds |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, r in sorted(rows.items(), key=lambda kv: -(kv[1]["coverage"] + kv[1]["mutation"])):
        print(f"| {name} | {r['coverage']:,.0f} | {r['mutation']:,.0f} | {r['coverage'] + r['mutation']:,.0f} | "
              f"{r['chunks']:.0f} | {r['seconds']:,.0f} |")
    print(f"| **all** | {total['coverage']:,.0f} | {total['mutation']:,.0f} | "
          f"**{total['coverage'] + total['mutation']:,.0f}** | {total['chunks']:.0f} | {total['seconds']:,.0f} |")
    print()
    print(f"failures: {len(failures)}")
    for x in failures:
        print(f"- {x}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
