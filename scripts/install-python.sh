#!/usr/bin/env bash
# Makes `import radsim` work in Debian's python3 without PYTHONPATH: a .pth
# file in the user's site-packages (PYTHONUSERBASE, else ~/.local) that names
# this checkout's build/release/python, and .pydeps-ifc when
# scripts/install-ifcopenshell.sh has filled it. The module stays where the
# build puts it, so a rebuild is picked up without installing again; remove
# the file (printed) to undo. Run after `bash scripts/run.sh` (or build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
test -f "$root/build/release/python/radsim/__init__.py" \
  || { echo "install-python.sh: build first (bash scripts/build.sh release)" >&2; exit 1; }
site=$(/usr/bin/python3 -c "import site; print(site.getusersitepackages())")
mkdir -p "$site"
{
  echo "$root/build/release/python"
  [ -d "$root/.pydeps-ifc" ] && echo "$root/.pydeps-ifc"
} > "$site/radsim.pth.tmp"
mv "$site/radsim.pth.tmp" "$site/radsim.pth"
echo "$site/radsim.pth"
