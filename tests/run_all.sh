#!/usr/bin/env bash
# Every test: the Rust suite (`cargo test`) and the Python package's (pytest), after
# installing what they need — pyarrow (an independent Parquet reader), headless Chromium
# and tidy (the HTML report is loaded in a real browser and validated), and the Python
# package itself with pytest, polars, DuckDB, matplotlib and pandas. Run from anywhere:
#     bash tests/run_all.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/gearsim-target}"
pip() { python3 -m pip install --quiet --disable-pip-version-check "$@"; }

python3 -c "import pyarrow" 2>/dev/null || pip pyarrow
if ! command -v chromium >/dev/null || ! command -v tidy >/dev/null; then
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium tidy >/dev/null
fi

# The Rust suite.
cargo test

# The Python package, built by maturin in the same target folder (the optimised dev
# profile, so it reuses the build above), and its tests.
pip pytest polars duckdb matplotlib pandas
pip ./python
python3 -m pytest -q python/tests
