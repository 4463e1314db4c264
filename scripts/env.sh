# Source this to use the pip-only install: venv + workspace overlay.
# shellcheck shell=bash
_ethd_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$_ethd_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$_ethd_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# shellcheck disable=SC1091
source "$_ethd_root/install/setup.bash"
unset _ethd_root
# `ethd` on the pip-only install
ethd() { python -m ethd_tools.cli "$@"; }
