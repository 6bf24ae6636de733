#!/usr/bin/env bash
# The Python package end to end: lints its Rust half, builds the wheel (maturin, from
# PyPI), installs that wheel with Stable-Baselines3 (its torch from PyPI: about 4 GB of
# CUDA wheels, run on the CPU) into a fresh virtual environment, and runs the tests
# (python/tests) and the examples from outside the checkout, so nothing is read from the
# source tree. Each step prints its time; it says why when it skips.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
T0=$SECONDS
lap() { echo "python-e2e: $1 after $((SECONDS - T0)) s"; }
if ! command -v python3 >/dev/null 2>&1; then
  echo "python-e2e: skipped: no python3"
  exit 0
fi
if ! python3 -m venv --help >/dev/null 2>&1; then
  (apt-get install -y -qq python3-venv >/dev/null 2>&1) || { echo "python-e2e: skipped: no python3 venv module"; exit 0; }
fi
cargo clippy --quiet -p sfsl-python --all-targets -- -D warnings
lap "clippy"
WORK=$(mktemp -d /tmp/sfsl-py.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
python3 -m venv "$WORK/venv"
PY="$WORK/venv/bin/python"
if ! "$PY" -m pip install --quiet --upgrade pip >/dev/null 2>&1; then
  echo "python-e2e: skipped: pip cannot reach PyPI"
  exit 0
fi
"$PY" -m pip install --quiet "maturin>=1.5,<2"
(cd python && "$WORK/venv/bin/maturin" build --quiet --release -o "$WORK/wheels")
WHEEL=$(ls "$WORK"/wheels/sfsl-*.whl)
echo "python-e2e: wheel $(basename "$WHEEL"): $(du -k "$WHEEL" | cut -f1) kB"
lap "built the wheel"
"$PY" -m pip install --quiet --progress-bar off "$WHEEL[test,sb3]"
lap "installed the wheel with Stable-Baselines3"
mkdir "$WORK/elsewhere"
cd "$WORK/elsewhere"
"$PY" -c "import sfsl, pathlib; assert '/site-packages/' in sfsl.__file__, sfsl.__file__; print('python-e2e: sfsl from', pathlib.Path(sfsl.__file__).parent)"
CI=1 "$PY" -m pytest -q -p no:cacheprovider "$ROOT/python/tests"
lap "tests"
"$PY" "$ROOT/python/examples/tabular_q.py" 500 | tail -2
"$PY" "$ROOT/python/examples/bench.py" 3
lap "examples"
echo "python-e2e: ok in $((SECONDS - T0)) s"
