#!/usr/bin/env bash
# Set up shape_compliance from nothing on a machine without ROS: a virtual environment with
# ROS 2 Jazzy from PyPI wheels, shape_compliance_msgs built with rosidl into it, and this
# package installed. Idempotent: a second run only redoes what is missing.
#
# Usage: tools/setup_env.sh [VENV_DIR]   (default: .venv in the repository root)
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv=${1:-${SHAPE_COMPLIANCE_VENV:-$repo/.venv}}
stamp=$venv/.shape_compliance_stamp

log() { printf '[setup] %s\n' "$*" >&2; }
trap 'log "failed (line $LINENO, exit $?)"' ERR

pick_python() {
  # rclpy wheels exist for CPython 3.10-3.13; Jazzy itself runs on 3.12.
  local cand
  for cand in python3.12 /root/.pyenv/versions/3.12*/bin/python3.12 python3.13 python3.11 \
              python3.10 python3; do
    if command -v "$cand" >/dev/null 2>&1 && "$cand" -c \
        'import sys; sys.exit(not (3, 10) <= sys.version_info[:2] <= (3, 13))' 2>/dev/null; then
      command -v "$cand"; return 0
    fi
  done
  log 'no CPython 3.10-3.13 found'; return 1
}

need_tools() {
  local missing=()
  command -v cmake >/dev/null || missing+=(cmake)
  command -v g++ >/dev/null || missing+=(g++)
  if [ ${#missing[@]} -gt 0 ]; then
    log "installing ${missing[*]} from Debian"
    if [ "$(id -u)" = 0 ]; then
      apt-get update -qq && apt-get install -y -qq cmake g++ >/dev/null
    else
      sudo apt-get update -qq && sudo apt-get install -y -qq cmake g++ >/dev/null
    fi
  fi
}

# The cmake exports in the wheels name the manylinux build's Python; point them at ours.
fix_cmake_exports() {
  local py_inc np_inc
  py_inc=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')
  np_inc=$("$venv/bin/python" -c 'import numpy; print(numpy.get_include())')
  { grep -rlZ '/opt/python/' --include='*.cmake' "$venv/share" 2>/dev/null || true; } \
    | xargs -0 -r sed -i -E \
    -e "s#/opt/python/cp3[0-9]+-cp3[0-9]+/lib/python3\.[0-9]+/site-packages/numpy/_core/include#$np_inc#g" \
    -e "s#/opt/python/cp3[0-9]+-cp3[0-9]+/include/python3\.[0-9]+#$py_inc#g"
}

hash_inputs() {
  cat "$repo/requirements-ros.txt" "$repo/requirements.txt" "$repo/msg_defs/CMakeLists.txt" \
      "$repo/msg_defs/package.xml" "$repo"/msg_defs/msg/*.msg | sha256sum | cut -d' ' -f1
}

main() {
  need_tools
  if [ ! -x "$venv/bin/python" ]; then
    local py; py=$(pick_python)
    log "creating $venv with $py"
    "$py" -m venv "$venv"
  fi
  local want; want=$(hash_inputs)
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    log 'installing pinned ROS 2 Jazzy wheels and Python dependencies (a few minutes)'
    "$venv/bin/python" -m pip install -q --disable-pip-version-check \
      -r "$repo/requirements-ros.txt" -r "$repo/requirements.txt" 2>&1 | grep -v 'is ignored' >&2 || true
    "$venv/bin/python" -c 'import rclpy, numpy, pybullet, mcap' >/dev/null
    fix_cmake_exports
    build_msgs
    echo "$want" > "$stamp"
  fi
  log 'installing shape_compliance'
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation \
    -e "$repo" 2>&1 | grep -v 'is ignored' >&2 || true
  "$venv/bin/python" -c 'import shape_compliance_msgs.msg, shape_compliance, sim_bridge' >/dev/null
  log "ready: $venv"
}

build_msgs() {
  log 'building shape_compliance_msgs with rosidl'
  local build="$venv/build/shape_compliance_msgs"
  rm -rf "$build"
  mkdir -p "$build"
  # rosidl runs its generators with the python it finds first on PATH: make that ours.
  PATH="$venv/bin:$PATH" AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv" \
    cmake -S "$repo/msg_defs" -B "$build" -DCMAKE_INSTALL_PREFIX="$venv" \
      -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$venv/bin/python" \
      -DPYTHON_EXECUTABLE="$venv/bin/python" >"$build/configure.log" 2>&1 \
    || { tail -40 "$build/configure.log" >&2; return 1; }
  PATH="$venv/bin:$PATH" cmake --build "$build" -j "$(nproc)" >"$build/build.log" 2>&1 \
    || { tail -40 "$build/build.log" >&2; return 1; }
  cmake --install "$build" >"$build/install.log" 2>&1 \
    || { tail -20 "$build/install.log" >&2; return 1; }
}

main "$@"
