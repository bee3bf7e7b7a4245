# Sourced by scripts/run and scripts/test: installs what the project needs on a
# fresh Debian machine with only Python 3, then activates .venv.
#   - Debian packages: graphviz (ts-drake diagram), Mesa EGL (headless VTK
#     rendering), Xvfb (the X display of camera.renderer gl), and, with
#     BOOTSTRAP_CHROMIUM=1, chromium (replay screenshot test);
#   - .venv from pyproject.toml, reinstalled whenever pyproject.toml changes.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

_missing_debs() {
  local pkg
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || echo "$pkg"
  done
}

_debs=(graphviz libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglx-mesa0 libgomp1 xvfb)
if [ "${BOOTSTRAP_CHROMIUM:-0}" = 1 ]; then _debs+=(chromium); fi
mapfile -t _need < <(_missing_debs "${_debs[@]}")
if [ ${#_need[@]} -gt 0 ]; then
  echo "bootstrap: installing Debian packages: ${_need[*]}" >&2
  _sudo=""; [ "$(id -u)" = 0 ] || _sudo="sudo"
  $_sudo apt-get update -qq >&2
  DEBIAN_FRONTEND=noninteractive $_sudo apt-get install -y -qq --no-install-recommends "${_need[@]}" >&2
fi

_stamp=".venv/.installed-$(sha1sum pyproject.toml | cut -c1-12)"
if [ ! -f "$_stamp" ]; then
  echo "bootstrap: creating .venv from pyproject.toml (a few minutes the first time)" >&2
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip >&2
  .venv/bin/python -m pip install -q -e ".[test]" >&2
  rm -f .venv/.installed-*
  touch "$_stamp"
fi
export PATH="$ROOT/.venv/bin:$PATH"
