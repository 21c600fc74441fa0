#!/bin/sh
# The honeybee cross-check (tests/honeybee/check.py) in a virtual
# environment: our two-group office run, its honeybee-layout results read
# by honeybee-radiance-postprocess, DA, sDA, ASE, LEED Option 1 and EN 17037
# compared; then tests/honeybee/model_check.py, the same on a model built
# with honeybee's API and imported from its model folder. Needs python3
# with venv and network access to PyPI the first time. DAYLIGHT_BIN names a built binary (default: a release build);
# HONEYBEE_VENV the environment (default: target/honeybee-venv).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
venv=${HONEYBEE_VENV:-$root/target/honeybee-venv}
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q -r "$root/tests/honeybee/requirements.txt"
bin=${DAYLIGHT_BIN:-}
if [ -z "$bin" ]; then
    cargo build --release --manifest-path "$root/Cargo.toml"
    bin=$root/target/release/daylight
fi
"$venv/bin/python" "$root/tests/honeybee/check.py" "$bin" "$root"
# A model built with honeybee's own API, translated to a model folder and
# imported (`daylight import honeybee`), compared the same way.
exec "$venv/bin/python" "$root/tests/honeybee/model_check.py" "$bin" "$root"
