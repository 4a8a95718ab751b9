#!/usr/bin/env python3
"""Prints the criterion results of the last `cargo bench` as a Markdown table: per benchmark the
median, the spread (median absolute deviation, and as a share of the median) and the mean's 95 %
confidence interval, read from CRITERION_DIR (default: $CARGO_TARGET_DIR/criterion, else
target/criterion).

Usage: tools/bench_table.py [FILTER ...]   (only benchmarks whose id contains one FILTER)
"""
import json
import os
import sys
from pathlib import Path


def unit(ns: float) -> str:
    for scale, name in ((1e9, "s"), (1e6, "ms"), (1e3, "µs")):
        if ns >= scale:
            return f"{ns / scale:.3g} {name}"
    return f"{ns:.3g} ns"


def main() -> int:
    root = Path(os.environ.get("CRITERION_DIR") or Path(os.environ.get("CARGO_TARGET_DIR", "target")) / "criterion")
    filters = sys.argv[1:]
    rows = []
    for estimates in sorted(root.glob("**/new/estimates.json")):
        bench = json.loads((estimates.parent / "benchmark.json").read_text())
        name = bench.get("full_id") or bench.get("title") or str(estimates.parent.parent.relative_to(root))
        if filters and not any(f in name for f in filters):
            continue
        e = json.loads(estimates.read_text())
        median = e["median"]["point_estimate"]
        mad = e["median_abs_dev"]["point_estimate"]
        low, high = e["mean"]["confidence_interval"]["lower_bound"], e["mean"]["confidence_interval"]["upper_bound"]
        rows.append((name, median, mad, low, high))
    if not rows:
        print(f"no criterion results under {root}", file=sys.stderr)
        return 1
    print("| benchmark | median | spread (MAD) | mean, 95 % CI |")
    print("|---|---|---|---|")
    for name, median, mad, low, high in rows:
        print(f"| `{name}` | {unit(median)} | {unit(mad)} ({100 * mad / median:.1f} %) | {unit(low)} – {unit(high)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
