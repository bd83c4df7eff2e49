#!/usr/bin/env bash
# Installs IfcOpenShell for radsim.ifc (the Python module's IFC reader): the
# wheel from PyPI, without its dependencies (Debian's python3-numpy, -shapely,
# -lark, -isodate, -dateutil, -pyparsing and -typing-extensions, which
# scripts/install-deps.sh installs), into .pydeps-ifc for Debian's python3.
# Idempotent; prints the folder to put on PYTHONPATH.
set -euo pipefail
cd "$(dirname "$0")/.."
version=0.9.0.post1
target=.pydeps-ifc
if ! PYTHONPATH=$target /usr/bin/python3 -c \
    "import ifcopenshell, sys; sys.exit(ifcopenshell.version != '$version')" 2>/dev/null; then
  rm -rf "$target"
  /usr/bin/python3 -m pip install -q --disable-pip-version-check --root-user-action=ignore --no-deps --target "$target" \
    "ifcopenshell==$version"
fi
PYTHONPATH=$target /usr/bin/python3 -c "import ifcopenshell.geom" \
  || { echo "install-ifcopenshell.sh: ifcopenshell does not import from $target" >&2; exit 1; }
echo "$(cd "$target" && pwd)"
