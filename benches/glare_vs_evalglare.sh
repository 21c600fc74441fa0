#!/usr/bin/env bash
# Annual DGP of the demo room's seated view (256 x 256 angular fisheye,
# tests/fixtures/glare/demo-room-view.vf, Oakland TMY3, 8760 hours): our path
# (`daylight glare --annual`: V.S products in chunks of hours, each hour's
# picture evaluated in memory) against Radiance's (dctimestep writes one
# picture per hour, evalglare evaluates each), timed side by side. evalglare
# is timed on N_RAD hours (default 20) and extrapolated to every daylight
# hour, stated as such. Correctness: DGP of the same hours, ours minus
# evalglare's (ours with --no-low-light, as evalglare 3.06 prints DGP).
# Needs Radiance on PATH (docs/radiance.md; RADIANCE_PYTHON a Python with
# numpy, default python3) and a built daylight (DAYLIGHT=path, default target/debug/daylight: the dev
# profile builds daylight-metrics and daylight-matrix at opt-level 3).
# Run from the repository root: bash benches/glare_vs_evalglare.sh [WORKDIR]
set -euo pipefail
for t in oconv vwrays rcontrib dctimestep evalglare; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
root=$(pwd)
DAYLIGHT=${DAYLIGHT:-$root/target/debug/daylight}
N_RAD=${N_RAD:-20}
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$work"
vf=$root/tests/fixtures/glare/demo-room-view.vf
scene=$root/scenes/demo-room
if [ ! -s view.mtx ]; then
  oconv "$scene/sky.rad" "$scene/room.rad" > room.oct
  # The view coefficient matrix: 65536 pixels x 146 patches (ground + MF:1).
  /usr/bin/time -f "rcontrib %e s" sh -c "vwrays -ff -x 256 -y 256 -pj 0 -vf '$vf' |
    rcontrib -ff -V- -ab 1 -ad 512 -lw 1e-3 -y 65536 \
      -bn 1 -b 'if(-Dz,0,-1)' -m groundglow \
      -e MF:1 -f reinhartb.cal -b rbin -bn Nrbins -m skyglow room.oct > view.mtx"
fi
[ -s oak.smx ] || "$DAYLIGHT" sky "$root/scenes/weather/oakland.epw" -m 1 > oak.smx 2>/dev/null
# Ours, CPU.
[ -s ours/glare.csv ] || /usr/bin/time -f "ours_cpu %e s %M KB" "$DAYLIGHT" glare --annual view.mtx oak.smx --vf "$vf" \
  --res 256 256 --backend cpu --no-low-light -o ours > ours.log
cat ours.log
# Radiance on N_RAD daylight hours spread over the year.
"${RADIANCE_PYTHON:-python3}" - "$N_RAD" <<'PY'
import sys
import numpy as np
n = int(sys.argv[1])
text = open("oak.smx").read()
head, body = text.split("\n\n", 1)
h = dict(l.split("=", 1) for l in head.splitlines() if "=" in l)
rows, cols = int(h["NROWS"]), int(h["NCOLS"])
m = np.array(body.split(), dtype=float).reshape(rows, cols, 3)
day = [t for t in range(cols) if m[:, t, :].any()]
pick = [day[int(j * len(day) / n)] for j in range(n)]
with open("hours.txt", "w") as f:
    f.write(" ".join(map(str, pick)) + "\n%d\n" % len(day))
with open("sub.smx", "w") as f:
    f.write("#?RADIANCE\nNROWS=%d\nNCOLS=%d\nNCOMP=3\nFORMAT=ascii\n\n" % (rows, n))
    for r in range(rows):
        f.write(" ".join("%g %g %g" % tuple(m[r, t]) for t in pick) + "\n")
PY
mkdir -p rad
start=$(date +%s.%N)
dctimestep -oc -o rad/h%04d.hdr -x 256 -y 256 view.mtx sub.smx
mid=$(date +%s.%N)
: > rad/dgp.txt
for f in rad/h*.hdr; do
  # dctimestep writes no VIEW: give evalglare the view.
  evalglare -vf "$vf" "$f" 2>/dev/null | awk '{print $2}' >> rad/dgp.txt
done
end=$(date +%s.%N)
echo "dctimestep $(echo "$mid - $start" | bc) s for $N_RAD pictures"
echo "evalglare $(echo "$end - $mid" | bc) s for $N_RAD pictures"
# Ours on the same N_RAD hours: CPU, and GPU products when an adapter exists
# (on a machine without a GPU that is lavapipe, Mesa's CPU Vulkan driver).
"$DAYLIGHT" glare --annual view.mtx sub.smx --vf "$vf" --res 256 256 --backend cpu \
  --no-low-light -o ours_sub > ours_sub.log
head -1 ours_sub.log
"$DAYLIGHT" glare --annual view.mtx sub.smx --vf "$vf" --res 256 256 --backend gpu \
  --no-low-light -o ours_sub_gpu > ours_sub_gpu.log 2>&1 || echo "no GPU run"
head -1 ours_sub_gpu.log
paste rad/dgp.txt <(tail -n +2 ours_sub/glare.csv | cut -d, -f2) > compare.txt
awk 'BEGIN {m = 0} {d = $1 - $2; if (d < 0) d = -d; if (d > m) m = d} END {print "max |DGP evalglare - ours| over the pictures:", m}' compare.txt
[ -s ours_sub_gpu/glare.csv ] && paste <(tail -n +2 ours_sub/glare.csv | cut -d, -f2) \
  <(tail -n +2 ours_sub_gpu/glare.csv | cut -d, -f2) |
  awk 'BEGIN {m = 0} {d = $1 - $2; if (d < 0) d = -d; if (d > m) m = d} END {print "max |DGP cpu - gpu|:", m}'
echo "hours $(head -1 hours.txt)"
echo "daylight hours $(sed -n 2p hours.txt)"
