#!/usr/bin/env bash
# Does `make test` reuse what `make demo` built? Lists the dependency artifacts of `cargo build`
# (the demo) that `cargo test --no-run` (the tests) does not use, i.e. the crates the test build
# would compile again with other features. Prints them and exits 1 when there are any.
# Usage: tools/check_feature_unification.sh   (uses CARGO_TARGET_DIR like cargo; builds both)
set -euo pipefail
cd "$(dirname "$0")/.."
artifacts() {
  cargo "$@" --message-format=json 2>/dev/null | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and not m["package_id"].startswith("path+"):
        for f in m["filenames"]:
            print(f)
' | sort -u
}
demo=$(mktemp) tests=$(mktemp)
trap 'rm -f "$demo" "$tests"' EXIT
artifacts build >"$demo"
artifacts test --no-run --benches --tests --lib --bins >"$tests"
missing=$(comm -23 "$demo" "$tests")
echo "demo build: $(wc -l <"$demo") dependency artifacts; the test build uses $(( $(wc -l <"$demo") - $(printf '%s' "$missing" | grep -c . || true) )) of them"
if [[ -n $missing ]]; then
  echo "built again by the tests (other features or profile):"
  printf '%s\n' "$missing" | sed 's|.*/||' | sed 's/^/  /'
  exit 1
fi
