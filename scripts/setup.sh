#!/usr/bin/env bash
# One-time (idempotent) set-up: .venv with the pinned ROS 2 Jazzy wheels and tools, the wheels'
# CMake path fix, and a colcon build of src/ into install/. A second run with nothing changed
# only checks stamps and returns in seconds.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
venv="$root/.venv"
python_bin="${PYTHON:-python3.11}"

die() { echo "setup: error: $*" >&2; exit 1; }
say() { echo "setup: $*"; }

# --- prerequisites, checked before anything slow happens --------------------------------------
command -v "$python_bin" >/dev/null 2>&1 || {
  if [ -z "${PYTHON:-}" ] && command -v python3 >/dev/null 2>&1 \
      && python3 -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    python_bin=python3
  else
    die "Python 3.11 is required (the ROS 2 Jazzy wheels on PyPI are built for CPython 3.11); set PYTHON=/path/to/python3.11"
  fi
}
"$python_bin" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' \
  || die "$python_bin is $("$python_bin" -V 2>&1), but the ROS 2 Jazzy wheels need CPython 3.11; set PYTHON=/path/to/python3.11"
"$python_bin" -c 'import venv, ensurepip' 2>/dev/null \
  || die "$python_bin lacks the venv/ensurepip modules (Debian: apt-get install python3.11-venv)"
"$python_bin" -c 'import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' \
  || die "Python headers (Python.h) not found for $python_bin (Debian: apt-get install python3.11-dev)"
for tool in cc c++ make git; do
  command -v "$tool" >/dev/null 2>&1 || die "'$tool' not found (Debian: apt-get install build-essential git)"
done

# --- optional system packages: Xvfb (the view's tests, a headless screen), Tk, tmux, Chromium
# Installed with apt-get only when missing, and only as root (or with password-less sudo); a
# machine without them still builds and runs everything else (the view's tests then skip).
apt_install() {  # apt_install PKG...: quiet, idempotent; 1 if it cannot be done here
  local sudo=''
  command -v apt-get >/dev/null 2>&1 || return 1
  if [ "$(id -u)" != 0 ]; then
    sudo -n true 2>/dev/null || return 1
    sudo='sudo -n'
  fi
  mkdir -p "$root/log"
  say "installing $* with apt-get (log: log/ethd-apt.log)"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get install -y -qq --no-install-recommends "$@" >>"$root/log/ethd-apt.log" 2>&1 && return 0
  $sudo apt-get update -qq >>"$root/log/ethd-apt.log" 2>&1 \
    && $sudo apt-get install -y -qq --no-install-recommends "$@" >>"$root/log/ethd-apt.log" 2>&1
}
view_pkgs=()
command -v Xvfb >/dev/null 2>&1 || view_pkgs+=(xvfb xauth)
# tmux: the teleop test drives `ethd teleop` in a detached tmux session
command -v tmux >/dev/null 2>&1 || view_pkgs+=(tmux)
# Tk of Debian's own Python comes as python3-tk (a Python built elsewhere brings its own or not)
if ! "$python_bin" -c 'import tkinter' 2>/dev/null \
    && [ "$(readlink -f "$(command -v "$python_bin")")" = "/usr/bin/python3.11" ]; then
  view_pkgs+=(python3-tk)
fi
if [ ${#view_pkgs[@]} -gt 0 ] && ! apt_install "${view_pkgs[@]}"; then
  say "note: could not install ${view_pkgs[*]} (needs apt-get and root or sudo); 'ethd view' needs a display and Tk, the teleop test tmux; their tests will be skipped"
fi
# Chromium: the docs test opens the built site in headless Chromium (skipped without it); apart
# from the list above, so that a system without a 'chromium' package still gets Xvfb and Tk,
# and tried once (log/.ethd-no-chromium remembers a failed try: delete it to try again)
no_chromium="$root/log/.ethd-no-chromium"
if [ ! -x /usr/bin/chromium ] && [ ! -f "$no_chromium" ] && ! apt_install chromium; then
  mkdir -p "$root/log" && touch "$no_chromium"
  say "note: could not install chromium (needs apt-get, root or sudo, and Debian's chromium package); the docs test's browser check will be skipped"
fi
"$python_bin" -c 'import tkinter' 2>/dev/null \
  || say "note: $python_bin has no tkinter: 'ethd view' will not open a window (Debian: apt-get install python3-tk)"

# --- virtual environment and pinned packages ---------------------------------------------------
stamp_pip="$venv/.ethd-pip-stamp"
if [ ! -x "$venv/bin/python" ]; then
  say "creating $venv"
  "$python_bin" -m venv "$venv"
fi
if [ ! -f "$stamp_pip" ] || [ requirements.txt -nt "$stamp_pip" ] || [ constraints.txt -nt "$stamp_pip" ]; then
  say "installing pinned requirements (ROS 2 Jazzy wheels, numpy, filterpy, rosbags, mkdocs, ...)"
  mkdir -p "$root/log"
  if ! "$venv/bin/python" -m pip install --disable-pip-version-check -r requirements.txt -c constraints.txt \
        >"$root/log/ethd-pip.log" 2>&1; then
    grep -v '^WARNING: Location' "$root/log/ethd-pip.log" | tail -n 20 >&2
    die "pip install failed; full log: log/ethd-pip.log (the package registry must be reachable)"
  fi
  rm -f "$venv/.ethd-cmake-stamp"
  touch "$stamp_pip"
fi

# --- the wheels' exported CMake targets name the build machine's Python: point them here ----
stamp_cmake="$venv/.ethd-cmake-stamp"
if [ ! -f "$stamp_cmake" ]; then
  say "rewriting the wheels' CMake Python include paths for this interpreter"
  "$venv/bin/python" "$root/scripts/fix_wheel_cmake.py" "$venv"
  touch "$stamp_cmake"
fi

# --- colcon build of the workspace -------------------------------------------------------------
stamp_build="$root/install/.ethd-build-stamp"
if [ ! -f "$stamp_build" ] || [ -n "$(find src -newer "$stamp_build" -not -name '*.pyc' -not -path '*/__pycache__*' -print -quit)" ]; then
  say "building the workspace with colcon (install/)"
  export PATH="$venv/bin:$PATH"
  # shellcheck disable=SC1091
  source "$venv/bin/activate"
  export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
  export CMAKE_PREFIX_PATH="$venv${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
  log="$root/log/ethd-build.log"
  mkdir -p "$root/log"
  if ! colcon build --merge-install --symlink-install --base-paths src \
        --cmake-args -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF \
        --event-handlers console_cohesion- summary+ >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    die "colcon build failed; full log: $log"
  fi
  touch "$stamp_build"
fi
say "ready (venv: .venv, workspace: install/)"
