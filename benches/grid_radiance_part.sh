#!/bin/sh
# Radiance's five-phase recipe on a part of issue 23's 100,000-sensor
# office grid (every 50th sensor of benches/grid_100k.sh's grid: 2,000
# spread over the floor), at the draft preset's settings, timed stage by
# stage to be scaled to 100,000 (x50, saying so) beside
# benches/results/grids.md:
#   V    rfluxmtx -I+ -ab 4 -ad 1024 -lw 1e-4, sensors to the window's Klems patches
#   Vd   rfluxmtx -I+ -ab 1 -ad 1024 -lw 1e-4, every material black
#   Cds  one rtrace -I+ -ab 1 -ad 1024 -lw 1e-4 per sun (a `light` of radiance 1
#        through the BSDF window, black room: make_five_phase.sh's recipe at
#        draft's -ad), timed for SUNS suns (default 8) and scaled to the 556
#        suns daylight traces
#   products  dctimestep V T D S and Vd T Dd Sd over the year (D, Dd, S, Sd
#        made first, not timed: shared with any grid)
# Put Radiance on PATH first (eval "$(tools/radiance-oracle.sh)" or
# docs/radiance.md). Prints seconds per stage.
set -eu
for t in oconv rfluxmtx rtrace gendaymtx dctimestep; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH" >&2; exit 1; }
done
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SUNS=${SUNS:-8}
# Every STEP-th sensor of the 100,000 (50: 2,000 sensors).
STEP=${STEP:-50}
T=$(mktemp -d /tmp/daylight-radiance-XXXXXX)
trap 'rm -rf "$T"' EXIT
cp -r "$ROOT/scenes/office/." "$T/"
cd "$T"
python3 - "$STEP" <<'PY'
import sys
step = int(sys.argv[1])
cols, n = 250, 100000
rows = -(-n // cols)
with open("part.pts", "w") as f:
    for i in range(0, n, step):
        r, c = divmod(i, cols)
        f.write(f"{0.5 + 5.0 * (c + 0.5) / cols:.4f} {0.5 + 7.0 * (r + 0.5) / rows:.4f} 0.8 0 0 1\n")
PY
N=$(wc -l < part.pts)
cat > window_in.rad <<'R'
#@rfluxmtx h=kf u=+Z
void glow window_glow 0 0 4 1 1 1 0
window_glow polygon window_in 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9
R
cat > window_out.rad <<'R'
#@rfluxmtx h=kf u=+Z
void polygon window_out 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9
R
cat > sky.rad <<'R'
#@rfluxmtx h=u u=+Y
void glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
#@rfluxmtx h=r1 u=+Y
void glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
R
awk '/^void /{print "void plastic " $3 "\n0\n0\n5 0 0 0 0 0\n"}' materials.mat > black.mat
printf '!xform black.mat\n!xform room.rad\n!xform desks.rad\n!xform exterior.rad\n' > black.rad
oconv office.rad > office.oct
oconv black.rad > black.oct
oconv black.rad window_blinds_bsdf.rad > cds_base.oct
EPW="$ROOT/scenes/weather/oakland.epw"
gendaymtx -m 1 "$EPW" > s.smx 2> /dev/null
gendaymtx -d -m 1 "$EPW" > sd.smx 2> /dev/null
rfluxmtx -c 256 -ab 2 -lw 1e-5 -n 2 -ff window_out.rad sky.rad -i office.oct > d.mtx 2> /dev/null
rfluxmtx -c 256 -ab 0 -lw 1e-5 -n 2 -ff window_out.rad sky.rad -i black.oct > dd.mtx 2> /dev/null
now() { date +%s.%N; }
t0=$(now)
rfluxmtx -I+ -y "$N" -ab 4 -ad 1024 -lw 1e-4 -n 2 -ff - window_in.rad -i office.oct < part.pts > v.mtx
t1=$(now)
rfluxmtx -I+ -y "$N" -ab 1 -ad 1024 -lw 1e-4 -n 2 -ff - window_in.rad -i black.oct < part.pts > vd.mtx
t2=$(now)
# SUNS suns facing the window, spread over the sky (MF:6 is finer; only
# the time per sun matters here).
python3 - "$SUNS" <<'PY' > suns.txt
import math, sys
n = int(sys.argv[1])
for k in range(n):
    alt = math.radians(15 + 50 * k / max(n - 1, 1))
    az = math.radians(-60 + 120 * k / max(n - 1, 1))
    print(f"{math.cos(alt) * math.sin(az):.6f} {-math.cos(alt) * math.cos(az):.6f} {math.sin(alt):.6f}")
PY
t3=$(now)
while read -r dx dy dz; do
    printf 'void light solar 0 0 3 1 1 1\nsolar source sun 0 0 4 %s %s %s 0.533\n' "$dx" "$dy" "$dz" > sun1.rad
    oconv -i cds_base.oct sun1.rad > sun1.oct
    rtrace -h -I+ -ab 1 -ad 1024 -lw 1e-4 -aa 0 -dc 1 -dt 0 -dj 0 -n 2 sun1.oct < part.pts > /dev/null
done < suns.txt
t4=$(now)
dctimestep -of v.mtx blinds30.xml d.mtx s.smx > e3.mtx
dctimestep -of vd.mtx blinds30.xml dd.mtx sd.smx > e3d.mtx
t5=$(now)
python3 - "$N" "$SUNS" "$t0" "$t1" "$t2" "$t3" "$t4" "$t5" <<'PY'
import sys
n, suns = int(sys.argv[1]), int(sys.argv[2])
t0, t1, t2, t3, t4, t5 = map(float, sys.argv[3:])
cds = (t4 - t3) / suns * 556
print(f"radiance, {n} sensors: V {t1-t0:.1f} s, Vd {t2-t1:.1f} s, "
      f"Cds {t4-t3:.1f} s for {suns} suns ({cds:.1f} s scaled to 556), products {t5-t4:.1f} s")
s = 100000 / n
print(f"scaled to 100,000 sensors (x{s:.0f}): V {(t1-t0)*s:.0f} s, Vd {(t2-t1)*s:.0f} s, "
      f"Cds {cds*s:.0f} s, products {(t5-t4)*s:.0f} s, total {((t2-t0)+cds+(t5-t4))*s:.0f} s")
PY
