#!/usr/bin/env bash
# The Python bindings (crates/python) end to end: a fresh venv with maturin,
# numpy and dask[distributed]; the wheel built by maturin in the workspace's
# target dir; then crates/python/tests/test_dask.py (API checks, and three
# simulated lines calibrated on a two-worker Dask LocalCluster, compared with
# the `wobble` CLI). Its last line is `N passed, M failed`.
#
# If the build tools cannot be installed (no package registry), it prints
# `python bindings test SKIPPED: ...` and exits 0 on a developer's machine,
# but fails under CI=true (CI must not pass by skipping); any failure after
# the install fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

python=${PYTHON:-python3}
work=$(mktemp -d "${TMPDIR:-/tmp}/wobble-python-test.XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "python bindings: venv in $work/venv ($("$python" --version 2>&1))"
"$python" -m venv "$work/venv"
venv_python="$work/venv/bin/python"

if ! "$venv_python" -m pip install --disable-pip-version-check --quiet \
    "maturin>=1.5,<2" "numpy>=1.16" "dask[distributed]" >"$work/pip.log" 2>&1; then
    reason=$(grep -E 'ERROR|error|Could not|No matching' "$work/pip.log" | tail -n 1 || true)
    if [ "${CI:-}" = "true" ]; then
        echo "python bindings test FAILED: cannot install build tools (${reason:-pip install failed}); CI needs them"
        exit 1
    fi
    echo "python bindings test SKIPPED: cannot install build tools (${reason:-pip install failed})"
    exit 0
fi
"$venv_python" -m pip list --disable-pip-version-check 2>/dev/null | grep -iE '^(maturin|numpy|dask|distributed) ' || true

# The cargo target dir (the workspace's default, or CARGO_TARGET_DIR): maturin
# builds there, so the workspace crates compiled by `cargo build/test
# --release` are reused, and the CLI the tests compare against lives there.
target_dir=$(cargo metadata --format-version 1 --no-deps |
    "$venv_python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')

# The CLI, as `cargo test --workspace --release` builds it (for the CLI's
# own tests): a no-op right after that command. `cargo build -p wobble-cli`
# would build it again, with the features of that package alone.
cargo test --workspace --release --no-run
export WOBBLE_BIN="$target_dir/release/wobble"

"$work/venv/bin/maturin" build --release -m crates/python/Cargo.toml --interpreter "$venv_python" \
    --out "$work/wheels"
"$venv_python" -m pip install --disable-pip-version-check --quiet --no-index --find-links "$work/wheels" wobble
"$venv_python" -c 'import wobble; print("installed wobble", wobble.__version__, "from", wobble.__file__)'

# Outside the source tree, so `import wobble` is the installed wheel.
cd "$work"
"$venv_python" "$repo/crates/python/tests/test_dask.py"
