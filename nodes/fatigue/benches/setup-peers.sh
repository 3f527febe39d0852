#!/usr/bin/env bash
# Puts the peers of the rainflow benchmark (pyLife, the `rainflow` package, numpy) in a virtual
# environment and prints the command that runs the benchmark side by side with them.
set -euo pipefail
venv="${1:-$(cd "$(dirname "$0")/../../.." && pwd)/.venv-bench}"
python3 -m venv "$venv"
"$venv/bin/pip" install -q "pylife==2.3.1" "rainflow==3.2.0" numpy
echo "BRASH_BENCH_PYTHON=$venv/bin/python cargo bench -p brash-fatigue --bench rainflow"
