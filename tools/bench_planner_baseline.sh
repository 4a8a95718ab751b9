#!/usr/bin/env bash
# The planner's before/after table of BENCHMARKS.md: runs `cargo bench --bench planner` of a base
# commit (default: 157bc86, the planner before the lattice search and the kept index) in a
# temporary worktree, then this checkout's, one after the other in the same session, and prints
# each benchmark's median with the ratio of the same-named benchmark of the base.
#
# Usage: tools/bench_planner_baseline.sh [BASE]   (CARGO_TARGET_DIR is shared by both builds)
# "now" is this checkout's working tree as it is when its build starts: run the script from a
# clean worktree of the commit to measure (git worktree add --detach DIR COMMIT) if you keep
# editing meanwhile.
set -euo pipefail
base=${1:-157bc86}
root=$(cd "$(dirname "$0")/.." && pwd)
out=$(mktemp -d)
worktree=$out/base
git -C "$root" worktree add --detach "$worktree" "$base" >/dev/null
trap 'git -C "$root" worktree remove --force "$worktree" 2>/dev/null; rm -rf "$out"' EXIT
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target}
# Both builds share the target directory and the crate's file names, and cargo's freshness check
# can take one checkout's build for the other's: the crate is cleaned before each build.
(cd "$worktree" && cargo clean --quiet --release -p inhand && CRITERION_HOME=$out/before cargo bench --quiet --bench planner >/dev/null)
(cd "$root" && cargo clean --quiet --release -p inhand && CRITERION_HOME=$out/after cargo bench --quiet --bench planner >/dev/null)
python3 - "$out/before" "$out/after" "$base" <<'EOF'
import json, sys
from pathlib import Path

def medians(root):
    found = {}
    for estimates in Path(root).glob("**/new/estimates.json"):
        bench = json.loads((estimates.parent / "benchmark.json").read_text())
        found[bench["full_id"]] = json.loads(estimates.read_text())["median"]["point_estimate"]
    return found

def unit(ns):
    for scale, name in ((1e9, "s"), (1e6, "ms"), (1e3, "µs")):
        if ns >= scale:
            return f"{ns / scale:.3g} {name}"
    return f"{ns:.3g} ns"

before, after, base = medians(sys.argv[1]), medians(sys.argv[2]), sys.argv[3]
# Point counts are part of some ids; compare on the id without them.
strip = lambda name: name.rsplit("/", 1)[0] if name.endswith("pts") else name
before_by = {strip(k): v for k, v in before.items()}
print(f"| benchmark | {base} | now | now / {base} |")
print("|---|---|---|---|")
for name in sorted(after):
    old = before_by.get(strip(name))
    ratio = f"{after[name] / old:.3f}x" if old else "(new)"
    print(f"| `{name}` | {unit(old) if old else '-'} | {unit(after[name])} | {ratio} |")
EOF
