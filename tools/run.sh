#!/usr/bin/env bash
# One entry point for a fresh machine: set everything up, then run the demo or the tests.
#
#   tools/run.sh demo [demo options]    the snake crossing a peg array through the real nodes
#   tools/run.sh test [pytest options]  flake8 and the whole test suite
#   tools/run.sh bench [--quick]        every benchmark under bench/, with a summary table
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${SHAPE_COMPLIANCE_VENV:-$repo/.venv}
"$repo/tools/setup_env.sh" "$venv"
export PATH="$venv/bin:$PATH"
cd "$repo"
job=${1:-demo}
shift || true
case "$job" in
  demo)
    exec "$venv/bin/demo" "$@" ;;
  test)
    "$venv/bin/python" -m flake8
    exec "$venv/bin/python" -m pytest -q -p no:cacheprovider "$@" ;;
  bench)
    exec "$venv/bin/python" bench/run_all.py "$@" ;;
  *)
    echo "usage: tools/run.sh {demo|test|bench} [args]" >&2; exit 64 ;;
esac
