#!/usr/bin/env bash
# The Python package end to end: lints its Rust half, builds and installs it with pip
# into a fresh virtual environment (maturin, gymnasium, numpy and pytest from PyPI),
# runs its tests (python/tests) and the two examples briefly. Prints why when it skips.
set -euo pipefail
cd "$(dirname "$0")/.."
T0=$SECONDS
if ! command -v python3 >/dev/null 2>&1; then
  echo "python-e2e: skipped: no python3"
  exit 0
fi
if ! python3 -m venv --help >/dev/null 2>&1; then
  (apt-get install -y -qq python3-venv >/dev/null 2>&1) || { echo "python-e2e: skipped: no python3 venv module"; exit 0; }
fi
cargo clippy --quiet -p sfsl-python --all-targets -- -D warnings
VENV=$(mktemp -d /tmp/sfsl-venv.XXXXXX)
trap 'rm -rf "$VENV"' EXIT
python3 -m venv "$VENV"
if ! "$VENV/bin/pip" install --quiet --upgrade pip >/dev/null 2>&1; then
  echo "python-e2e: skipped: pip cannot reach PyPI"
  exit 0
fi
"$VENV/bin/pip" install --quiet "./python[test]"
echo "python-e2e: built and installed after $((SECONDS - T0)) s"
"$VENV/bin/python" -m pytest -q python/tests
"$VENV/bin/python" python/examples/tabular_q.py 500 | tail -2
"$VENV/bin/python" python/examples/bench.py
echo "python-e2e: ok in $((SECONDS - T0)) s"
