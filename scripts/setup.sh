#!/usr/bin/env bash
# Set up everything CASSL needs, idempotently: Debian build/EGL packages when missing, .venv from
# requirements.lock, the interface packages built with cmake from the ROS 2 wheels, and the cassl package itself.
# Each step is skipped when its inputs have not changed since it last succeeded (a no-op run takes ~1 s).
# `setup.sh --dependencies` stops before the cassl package (docker/Dockerfile caches that layer).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PY="$VENV/bin/python"
say() { echo "[setup] $*" >&2; }

# digest PATTERN...: hash of the files the patterns match in the checkout (globs expand there).
digest() { (cd "$ROOT" && cat $* | sha256sum | cut -d' ' -f1); }
fresh() { [ -f "$VENV/.stamp-$1" ] && [ "$(cat "$VENV/.stamp-$1")" = "$2" ]; }
stamp() { echo "$2" > "$VENV/.stamp-$1"; }

# 1. System packages: compilers and cmake for cassl_msgs, EGL/Mesa for offscreen rendering, and for Debian's own
#    Python 3.11 its venv module and headers.
PYTHON="${PYTHON:-$(command -v python3.11 || command -v python3)}"
missing=()
if [ ! -x "$PY" ] && [[ "$(readlink -f "$PYTHON")" == /usr/bin/* ]]; then
  "$PYTHON" -c 'import ensurepip' 2>/dev/null || missing+=(python3-venv)
  "$PYTHON" -c 'import sysconfig, os; assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' \
    2>/dev/null || missing+=(python3-dev)
fi
command -v cmake >/dev/null || missing+=(cmake)
command -v ninja >/dev/null || missing+=(ninja-build)
command -v g++ >/dev/null || missing+=(g++)
ldconfig -p | grep -q 'libEGL.so.1 ' || missing+=(libegl1)
ldconfig -p | grep -q 'libEGL_mesa.so.0 ' || missing+=(libegl-mesa0 libgl1-mesa-dri)
if [ ${#missing[@]} -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >&2
fi

# 2. The virtual environment, on Python 3.11 (the ROS 2 Jazzy wheels are built for it).
if [ ! -x "$PY" ]; then
  "$PYTHON" -c 'import sys; assert sys.version_info[:2] == (3, 11), sys.version' \
    || { say "Python 3.11 is required (set PYTHON=/path/to/python3.11)"; exit 1; }
  "$PYTHON" -c 'import sysconfig, os; assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' \
    || { say "Python headers missing: install python3-dev (or your Python's dev package)"; exit 1; }
  say "creating $VENV"
  "$PYTHON" -m venv "$VENV"
fi

# 3. Python dependencies, exactly as locked: every one with --no-deps but torch, which comes with its own (none
#    beyond the lock for a CPU wheel such as a local one pip's find-links offer; PyPI's Linux build brings its CUDA
#    libraries). TORCH_INDEX_URL picks another index for it, e.g. https://download.pytorch.org/whl/cpu.
lock="$(digest requirements.lock)"
if ! fresh lock "$lock"; then
  say "installing requirements.lock"
  torch="$(grep '^torch==' "$ROOT/requirements.lock")"
  { grep -v '^torch==' "$ROOT/requirements.lock" \
      | "$PY" -m pip install -q --disable-pip-version-check --no-deps -r /dev/stdin \
    && "$PY" -m pip install -q --disable-pip-version-check ${TORCH_INDEX_URL:+--index-url "$TORCH_INDEX_URL"} "$torch"
  } > "$VENV/pip-lock.log" 2>&1 || { grep -v "^WARNING: Location" "$VENV/pip-lock.log" | tail -30 >&2; exit 1; }
  stamp lock "$lock"
fi

# 4. The interface packages (control_msgs and robotiq_3f_interfaces: the parts of upstream's that a Fetch and
#    its Robotiq 3-finger hand speak; tf2_msgs: /tf's messages; cassl_msgs: the project's):
#    rosidl code generation with cmake, installed into the venv's prefix.
build_interfaces() {  # build_interfaces PACKAGE STAMP INTERFACE_FOLDER...
  local pkg="$1" name="$2" key
  shift 2
  key="$(digest "$pkg/CMakeLists.txt $pkg/package.xml ${*/%//*}")$lock"
  fresh "$name" "$key" && return 0
  say "building $pkg"
  local build="$ROOT/build/$pkg"
  rm -rf "$build" && mkdir -p "$build"
  (cd "$build" && AMENT_PREFIX_PATH="$VENV" cmake "$ROOT/$pkg" -G Ninja -DCMAKE_PREFIX_PATH="$VENV" \
     -DCMAKE_INSTALL_PREFIX="$VENV" -DPython3_EXECUTABLE="$PY" -DBUILD_TESTING=OFF > cmake.log 2>&1 \
   && AMENT_PREFIX_PATH="$VENV" ninja install > ninja.log 2>&1) \
    || { say "$pkg build failed; see $build/cmake.log and $build/ninja.log"; tail -20 "$build"/*.log >&2; exit 1; }
  stamp "$name" "$key"
}
build_interfaces control_msgs control_msgs control_msgs/msg control_msgs/action
build_interfaces robotiq_3f_interfaces robotiq_3f_interfaces robotiq_3f_interfaces/msg robotiq_3f_interfaces/srv
build_interfaces tf2_msgs tf2_msgs tf2_msgs/msg
build_interfaces cassl_msgs msgs cassl_msgs/msg cassl_msgs/srv cassl_msgs/action
[ "${1:-}" = --dependencies ] && exit 0

# 5. The cassl package (editable: the checkout is the installation), with its console script and node registry.
pkg="$(digest pyproject.toml)$lock"
if ! fresh package "$pkg"; then
  say "installing cassl (editable)"
  "$PY" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e "$ROOT" > "$VENV/pip-editable.log" 2>&1 \
    || { cat "$VENV/pip-editable.log" >&2; exit 1; }
  stamp package "$pkg"
fi
