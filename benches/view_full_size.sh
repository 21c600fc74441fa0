#!/bin/sh
# Annual luminance at full size (issue 16): the office's occupant fisheye
# at RES x RES (default 1000), five-phase, every daylit hour of the Oakland
# year, at the standard preset, the hourly table (Ev, DGP, luminance
# statistics, glare sources) for every hour; images only with IMAGES=true
# (a year of 1000 x 1000 .hdr files is up to 17 GB).
#
#   cargo build --release --bin daylight
#   benches/view_full_size.sh            # RES=1000 MEMORY_GB=6.5
#   RES=4096 benches/view_full_size.sh   # the plan's estimate and refusal
#
# Prints the plan's estimates, then runs under /usr/bin/time -v (peak
# RSS), and prints the per-stage times of summary.txt, the cache and
# results sizes. Work folder: $WORK (default a temporary folder, kept).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${DAYLIGHT:-$root/target/release/daylight}
res=${RES:-1000}
memory=${MEMORY_GB:-6.5}
images=${IMAGES:-false}
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"
rm -rf "$work/office" "$work/weather"
cp -r "$root/scenes/office" "$work/office"
cp -r "$root/scenes/weather" "$work/weather"
rm -rf "$work/office/results"
cd "$work/office"
python3 - "$res" "$memory" "$images" <<'EOF'
import re, sys
res, memory, images = sys.argv[1], sys.argv[2], sys.argv[3]
s = open("daylight.toml").read()
s = s.replace("resolution = [64, 64]", f"resolution = [{res}, {res}]")
s = re.sub(r'hours = \[.*\].*', f'hours = "daylit"\nimages = {images}', s)
s = s.replace('preset = "draft"', 'preset = "standard"')
s = s.replace('method = "auto"', 'method = "five-phase"')
s = s.replace('backend = "auto"', f'backend = "auto"\nmax_memory_gb = {memory}\ncache_precision = "half"')
open("daylight.toml", "w").write(s)
EOF
echo "work folder: $work/office; $(nproc) cores; $(grep MemTotal /proc/meminfo)"
"$bin" plan daylight.toml | sed -n '/estimates per stage/,/^disk/p'
/usr/bin/time -v "$bin" run daylight.toml > run.log 2> time.log || {
    tail -20 run.log time.log
    exit 1
}
grep -E "Maximum resident|Elapsed" time.log
# The stages grouped by kind (735 tracing units of the view).
python3 - <<'PY'
import json, re
s = json.load(open("results/summary.json"))
groups = {}
for st in s["stages"]:
    name = re.sub(r" \d+\.\.\d+.*", "", st["stage"])
    name = re.sub(r":.*", "", name)
    g = groups.setdefault(name, [0, 0.0])
    g[0] += 1
    g[1] += st["seconds"]
for name, (n, t) in groups.items():
    print(f"{t:9.1f} s  {name} ({n} unit{'s' if n > 1 else ''})")
print(f"{s['seconds']:9.1f} s  total")
PY
echo "cache: $(du -sh results/cache | cut -f1), results without cache: $(du -sh --exclude=cache results | cut -f1)"
echo "hours in the table: $(($(wc -l < results/occupant.glare.csv) - 1))"
