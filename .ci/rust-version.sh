#!/usr/bin/env bash
# The declared rust-version (workspace Cargo.toml) is the toolchain every
# crate is built with: each manifest inherits it, and the toolchain that
# built and tested everything in this run is that version. A newer
# toolchain only proves the declared version if that version is installed
# too, so then this builds the workspace with it; if it is not installed,
# the claim is unchecked and this fails.
set -euo pipefail
cd "$(dirname "$0")/.."
declared=$(sed -n 's/^rust-version = "\([0-9.]*\)"$/\1/p' Cargo.toml)
if [ -z "$declared" ]; then
  echo "rust-version: the workspace Cargo.toml declares none" >&2
  exit 1
fi
missing=()
for manifest in crates/*/Cargo.toml xtask/Cargo.toml; do
  grep -q '^rust-version.workspace = true$' "$manifest" || missing+=("$manifest")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "rust-version: these manifests do not inherit the workspace's: ${missing[*]}" >&2
  exit 1
fi
active=$(rustc --version | awk '{print $2}')
# "1.95" declares 1.95.0; compare major.minor[.patch] numerically.
normalise() { awk -F. '{printf "%d.%d.%d\n", $1, $2, ($3 == "" ? 0 : $3)}' <<<"$1"; }
if [ "$(normalise "$active")" = "$(normalise "$declared")" ]; then
  echo "rust-version: $declared is the toolchain that built and tested this run (rustc $active)"
  exit 0
fi
if rustup toolchain list 2>/dev/null | grep -q "^$declared"; then
  echo "rust-version: building the workspace with the declared $declared (active rustc $active)"
  cargo "+$declared" check --workspace --all-targets --release
  exit 0
fi
echo "rust-version: declared $declared, but the active rustc is $active and toolchain $declared is not installed: the declared version is unchecked" >&2
exit 1
