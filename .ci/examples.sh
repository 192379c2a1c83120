#!/usr/bin/env bash
# CI: runs every example of every library crate, and fails if a library
# crate has none (README, "Examples"). The list comes from `cargo metadata`,
# so a new crate is held to the rule without touching this script. Not
# libraries: the `wobble` binary (wobble-cli), the Python module
# (wobble-python) and the project's automation (xtask). wobble-testdata is a
# library, but test support only (a dev-dependency where the tests find the
# sample files): nothing in it is for a user to copy, so it has no example.
set -euo pipefail
cd "$(dirname "$0")/.."
not_held="wobble-cli wobble-python xtask wobble-testdata"
plan=$(cargo metadata --no-deps --format-version 1 | python3 -c '
import json, sys
skip = set(sys.argv[1].split())
missing, owner = [], {}
for p in sorted(json.load(sys.stdin)["packages"], key=lambda p: p["name"]):
    name = p["name"]
    examples = sorted(t["name"] for t in p["targets"] if "example" in t["kind"])
    for e in examples:
        if e in owner:
            sys.exit(f"examples: {e} is an example of both {owner[e]} and {name}")
        owner[e] = name
    if name in skip:
        continue
    if not examples:
        missing.append(name)
    for e in examples:
        print(name, e)
if missing:
    sys.exit("examples: library crates without an example: " + ", ".join(missing))
' "$not_held")
# Run from the workspace root without `-p`: cargo finds the example among
# the members and builds it with the workspace's features, so the build of
# `cargo test --workspace --release` is reused (`-p CRATE` would resolve the
# features of that crate alone and rebuild its dependencies). Hence the
# names must be unique across the workspace, checked above.
count=0
while read -r package example; do
  echo "examples: $package --example $example"
  cargo run --release --quiet --example "$example" </dev/null
  count=$((count + 1))
done <<<"$plan"
echo "examples: $count ran"
