#!/bin/sh
# Prints the shell lines that put Radiance 6.0a on PATH for the comparison
# scripts (benches/, scenes/*/reference/, the fixture makers). Radiance
# comes from the PyPI package pyradiance 1.3.1, which bundles its binaries
# and .cal files; on first use this script makes a virtual environment and
# installs pyradiance and numpy into it. Usage, from anywhere:
#
#   eval "$(sh tools/radiance-env.sh)"
#
# RADIANCE_VENV chooses the environment's folder (default: .venv-radiance
# at the repository root, ignored by git). With a regular Radiance install
# on PATH instead, nothing here is needed: see docs/radiance.md.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
venv=${RADIANCE_VENV:-$root/.venv-radiance}
if [ ! -x "$venv/bin/python" ]; then
    echo "radiance-env: making $venv (pyradiance 1.3.1, numpy)" >&2
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install -q pyradiance==1.3.1 numpy >&2
fi
pkg=$("$venv/bin/python" -c 'import os, pyradiance; print(os.path.dirname(pyradiance.__file__))')
if [ ! -x "$pkg/bin/gendaymtx" ]; then
    echo "radiance-env: no Radiance binaries in $pkg/bin" >&2
    exit 1
fi
# Binaries on PATH, .cal files (reinhartb.cal, klems_full.cal, ...) on
# RAYPATH, and the environment's Python (with numpy and pyradiance) for
# the scripts' Python steps.
echo "export PATH=\"$pkg/bin:\$PATH\""
echo "export RAYPATH=\".:$pkg/lib\""
echo "export RADIANCE_PYTHON=\"$venv/bin/python\""
