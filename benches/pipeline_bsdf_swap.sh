#!/bin/sh
# A first five-phase `daylight run` of scenes/office, then a rerun after
# changing only the window's bsdf key (blinds30.xml -> a clear Klems
# BSDF), in a copy of the scene so the committed one stays as it is.
# Prints each run's summary (stage times, cache hits) and the wall time.
# Usage: [BACKEND=cpu] [PRESET=high] benches/pipeline_bsdf_swap.sh [DAYLIGHT_BINARY]   (from the
# repository root; default target/release/daylight or
# $CARGO_TARGET_DIR/release/daylight).
set -eu
BIN=${1:-${CARGO_TARGET_DIR:-target}/release/daylight}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cp -r scenes/office "$W/office"
# the weather the config names (../weather/oakland.epw)
cp -r scenes/weather "$W/weather"
rm -rf "$W/office/results" "$W/office/reference"
cp crates/bsdf/tests/fixtures/simple_klems_through_trans.xml "$W/office/clear.xml"
# BACKEND=cpu|gpu|auto sets simulation.backend (the scene's is auto),
# PRESET=draft|standard|high simulation.preset (the scene's is draft).
sed -i "s/^preset = \"draft\"/preset = \"${PRESET:-draft}\"/" "$W/office/daylight.toml"
sed -i "s/^backend = \"auto\"/backend = \"${BACKEND:-auto}\"/" "$W/office/daylight.toml"
now() { date +%s.%N; }
t0=$(now)
"$BIN" run --quiet "$W/office/daylight.toml"
t1=$(now)
sed -i 's/^bsdf = "blinds30.xml"/bsdf = "clear.xml"/' "$W/office/daylight.toml"
grep -q '^bsdf = "clear.xml"' "$W/office/daylight.toml"
cp "$W/office/results/desks.ill.mtx" "$W/blinds.ill.mtx"
cat "$W/office/results/summary.txt"
t2=$(now)
"$BIN" run --quiet "$W/office/daylight.toml"
t3=$(now)
cat "$W/office/results/summary.txt"
echo "first run:  $(echo "$t1 - $t0" | bc) s"
echo "BSDF swap:  $(echo "$t3 - $t2" | bc) s"
# Correctness: the annual illuminance sums (lux hours) of both runs.
for f in "$W/blinds.ill.mtx" "$W/office/results/desks.ill.mtx"; do
    printf '%s: ' "$(basename "$f")"
    python3 - "$f" <<'PY'
import sys, struct
data = open(sys.argv[1], "rb").read()
body = data[data.index(b"\n\n") + 2:]
vals = struct.unpack("<%df" % (len(body) // 4), body)
print("sum %.6e lux h over %d values" % (sum(vals), len(vals)))
PY
done
