#!/usr/bin/env bash
# The Python package end to end: lints its Rust half, builds the wheel (maturin, from
# PyPI), installs that wheel with Stable-Baselines3 (its torch from PyPI: about 4 GB of
# CUDA wheels, run on the CPU) into a fresh virtual environment, and runs the tests
# (python/tests) and the examples from outside the checkout, so nothing is read from the
# source tree. Each step prints its time. A missing python3, venv or package registry
# fails under CI, naming it, and is a visible skip elsewhere.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/ci-lib.sh
. "$ROOT/scripts/ci-lib.sh"
T0=$SECONDS
lap() { echo "python-e2e: $1 after $((SECONDS - T0)) s"; }
PYTHON=${PYTHON:-python3}
command -v "$PYTHON" >/dev/null 2>&1 || missing python-e2e "no python3 ($PYTHON) on PATH"
if ! "$PYTHON" -m venv --help >/dev/null 2>&1; then
  (apt-get install -y -qq python3-venv >/dev/null 2>&1) || missing python-e2e "no python3 venv module"
fi
cargo clippy --quiet -p sfsl-python --all-targets -- -D warnings
lap "clippy"
WORK=$(mktemp -d /tmp/sfsl-py.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
"$PYTHON" -m venv "$WORK/venv"
PY="$WORK/venv/bin/python"
"$PY" -m pip install --quiet --upgrade pip >/dev/null 2>&1 || missing python-e2e "pip cannot reach PyPI"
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
