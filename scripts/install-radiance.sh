#!/usr/bin/env bash
# Installs Radiance for `radsim bench effort`: the pyradiance wheel from PyPI
# (Radiance 6 binaries: oconv, rtrace, ...) into .venv-radiance, and records
# where its binaries are in .venv-radiance/bin-dir, which the bench reads.
# Idempotent; prints the directory of the binaries.
set -euo pipefail
cd "$(dirname "$0")/.."
version=1.3.1
venv=.venv-radiance
if [ ! -x "$venv/bin/python" ]; then
  if ! python3 -m venv "$venv" 2>/dev/null; then
    sudo_cmd=""; [ "$(id -u)" -ne 0 ] && sudo_cmd=sudo
    $sudo_cmd apt-get install -y -q python3-venv >/dev/null
    python3 -m venv "$venv"
  fi
fi
if ! "$venv/bin/python" -c "import pyradiance, sys; sys.exit(pyradiance.__version__ != '$version')" 2>/dev/null; then
  "$venv/bin/pip" install -q "pyradiance==$version"
fi
bin=$("$venv/bin/python" -c "import os, pyradiance; print(os.path.join(os.path.dirname(pyradiance.__file__), 'bin'))")
test -x "$bin/rtrace" || { echo "install-radiance.sh: no rtrace in $bin" >&2; exit 1; }
echo "$(cd "$bin" && pwd)" > "$venv/bin-dir"
cat "$venv/bin-dir"
