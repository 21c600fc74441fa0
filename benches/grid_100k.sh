#!/bin/sh
# Issue 23's large-grid benchmark: scenes/office with a grid of N sensors
# (default 100,000: 250 x 400 over the floor, x 0.5..5.5, y 0.5..7.5 m,
# 0.8 m high, facing up), five-phase, a year of Oakland weather, preset
# PRESET (default draft), products and tracer on the CPU, every other
# setting the default (max_memory_gb: a third of physical memory).
# Prints the plan's estimates, /usr/bin/time -v of `daylight run`, the
# time per stage (summary.json summed by kind), the cache and results
# sizes, and a correctness check of the results (sum and mean of the
# annual illuminance, and how many sensor-hours are lit); then deletes the
# results folder and its cache (they are tens of GB).
#
#   cargo build --release --bin daylight
#   benches/grid_100k.sh                 # N=100000 PRESET=draft
#   N=2000 benches/grid_100k.sh          # a part of the grid
#   EXTRA='cache_precision = "half"' benches/grid_100k.sh
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
N=${N:-100000}
PRESET=${PRESET:-draft}
EXTRA=${EXTRA:-}
BIN=${BIN:-$ROOT/target/release/daylight}
W=${WORK:-$(mktemp -d /tmp/daylight-grid-XXXXXX)}
trap 'rm -rf "$W"' EXIT
cp -r "$ROOT/scenes/office/." "$W/"
# Rows of 250 sensors (the whole grid's spacing for N = 100,000).
python3 - "$W/grid.pts" "$N" <<'PY'
import sys
path, n = sys.argv[1], int(sys.argv[2])
cols = 250
rows = -(-n // cols)
with open(path, "w") as f:
    for i in range(n):
        r, c = divmod(i, cols)
        f.write(f"{0.5 + 5.0 * (c + 0.5) / cols:.4f} {0.5 + 7.0 * (r + 0.5) / rows:.4f} 0.8 0 0 1\n")
PY
cat > "$W/daylight.toml" <<EOF
[site]
weather = "$ROOT/scenes/weather/oakland.epw"
[scene]
files = ["office.rad", "window_blinds_bsdf.rad"]
[[sensors]]
name = "floor"
file = "grid.pts"
[[windows]]
name = "south"
material = "blinds30"
bsdf = "blinds30.xml"
[simulation]
preset = "$PRESET"
backend = "cpu"
tracer = "cpu"
$EXTRA
[output]
direct_sun = true
EOF
cd "$W"
echo "== $N sensors, five-phase, $PRESET, $(nproc) cores, $(date -u +%FT%TZ), $(git -C "$ROOT" rev-parse --short HEAD)"
"$BIN" plan daylight.toml | grep -v '^  \[to run\]'
/usr/bin/time -v "$BIN" run daylight.toml > run.txt 2> time.txt || { cat run.txt time.txt; exit 1; }
grep -E 'Elapsed|Maximum resident|User time|System time' time.txt
python3 - <<'PY'
import array, json, collections, os
s = json.load(open("results/summary.json"))
t = collections.OrderedDict()
for st in s["stages"]:
    name = st["stage"]
    kind = name.split(" ")[0]
    if name.startswith("D . S") or name.startswith("Dd . Sd"):
        kind = "D.S"
    elif name.startswith("annual"):
        kind = "products"
    t[kind] = t.get(kind, 0.0) + st["seconds"]
print("time per stage (s):", ", ".join(f"{k} {v:.1f}" for k, v in t.items()), f"; total {s['seconds']:.1f}")
def du(p):
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(p) for f in fs)
cache = du("results/cache")
print(f"cache {cache/1e9:.2f} GB, results {(du('results') - cache)/1e9:.2f} GB")
for name in ["floor.ill.mtx", "floor.direct.ill.mtx"]:
    with open("results/" + name, "rb") as f:
        head = b""
        while not head.endswith(b"\n\n"):
            head += f.read(1)
        rows = cols = 0
        for l in head.decode().splitlines():
            if l.startswith("NROWS="): rows = int(l[6:])
            if l.startswith("NCOLS="): cols = int(l[6:])
        total, lit = 0.0, 0
        for _ in range(rows):
            row = array.array("f")
            row.frombytes(f.read(4 * cols))
            total += sum(row)
            lit += cols - row.count(0.0)
        print(f"{name}: {rows} x {cols}, sum {total:.6e} lux h, mean {total/(rows*cols):.2f} lux, {lit} lit sensor-hours")
PY
ls -la results
