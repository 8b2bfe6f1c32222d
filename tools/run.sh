#!/usr/bin/env bash
# One entry point for a fresh machine: set everything up, then run the demo or the tests.
#
#   tools/run.sh [SETUP OPTIONS] demo [demo options]   the snake crossing a peg array through the nodes
#   tools/run.sh [SETUP OPTIONS] test [pytest options] flake8 and the whole test suite
#   tools/run.sh [SETUP OPTIONS] bench [--quick]       every benchmark under bench/, with a summary table
#   tools/run.sh smoke [SETUP OPTIONS]                 imports, a controller, a short Fig. 2 run
#
# SETUP OPTIONS go to tools/setup_env.sh: --python PYTHON (or SHAPE_COMPLIANCE_PYTHON) picks the
# interpreter, --venv DIR (or SHAPE_COMPLIANCE_VENV) the venv. smoke with a named Python uses
# its own venv, build/venv-pyX.Y, so that checking another Python leaves .venv alone.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() {
  sed -n '4,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 64
}

setup_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --python|--venv) [ $# -ge 2 ] || usage; setup_args+=("$1" "$2"); shift 2 ;;
    --python=*|--venv=*) setup_args+=("$1"); shift ;;
    -h|--help) usage ;;
    -*) echo "tools/run.sh: unknown option $1" >&2; usage ;;
    *) break ;;
  esac
done
job=${1:-demo}
shift || true
if [ "$job" = smoke ]; then
  while [ $# -gt 0 ]; do
    case "$1" in
      --python|--venv) [ $# -ge 2 ] || usage; setup_args+=("$1" "$2"); shift 2 ;;
      --python=*|--venv=*) setup_args+=("$1"); shift ;;
      *) echo "tools/run.sh smoke: unknown argument $1" >&2; usage ;;
    esac
  done
  setup_args+=(--venv-per-python)
fi
case "$job" in demo|test|bench|smoke) ;; *) usage ;; esac

# A failed set-up has said why in its last line; stop there, before any later step.
venv=$("$repo/tools/setup_env.sh" "${setup_args[@]}")
export PATH="$venv/bin:$PATH"
cd "$repo"
case "$job" in
  demo)
    exec "$venv/bin/demo" "$@" ;;
  test)
    # numpy's SIMD kernels differ between CPUs: say which ones this run has.
    "$venv/bin/python" -c 'import numpy; numpy.show_runtime()' 2>&1 | sed 's/^/[numpy] /' >&2
    "$venv/bin/python" -m flake8
    exec "$venv/bin/python" -m pytest -q -p no:cacheprovider "$@" ;;
  bench)
    exec "$venv/bin/python" bench/run_all.py "$@" ;;
  smoke)
    exec "$venv/bin/python" tools/smoke.py ;;
esac
