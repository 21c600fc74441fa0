#!/bin/sh
# Times Radiance's five-phase recipe for the office's occupant fisheye
# (scenes/office/occupant.vf, blinds as a Klems BSDF, the Oakland year) at a
# low resolution and a sample of daylit hours, and scales it to a
# 1000 x 1000 picture for every daylit hour of the year: the Radiance side
# of benches/results/view_full_size.md. The recipe is
# scenes/office/reference/make_view5.sh (the settings of the accuracy
# reference): the view matrix V (vwrays -c 16 -pj .7 | rfluxmtx -ab 4 -ad
# 256), the direct view matrix Vd (-ab 1, black room), Dd (rfluxmtx -c 2000
# -ab 0), one rtrace -ab 0 picture of the hour's sun per hour (Cds), the two
# dctimestep products and the per-pixel sum V T D S - Vd T Dd Sd + Cds Ssun
# written as RGBE. evalglare of each picture is timed too but is not part
# of the recipe's total.
#
# Scaling assumptions (printed with the results):
#   - V, Vd, the sun pictures, dctimestep and the combination cost in
#     proportion to the pixels (rays or matrix rows): x (1000 / RES)^2;
#   - the sun pictures, dctimestep, the combination and the skies cost in
#     proportion to the hours: x 4385 / HOURS (the daylit hours of the
#     Oakland year, sun up or sky non-zero; hours without direct sun in
#     the sample make no sun picture, so the estimate carries the sample's
#     share of sunny hours);
#   - Dd does not depend on the view and is not scaled.
# Radiance runs under nice -n 10 (the machine is shared): on a loaded
# machine the wall times are longer than a quiet machine's; the CPU time
# (user + sys of each stage's processes, which use -n 2 where Radiance
# can) is the steadier figure.
#
# Usage (Radiance on PATH, docs/radiance.md; numpy from $RADIANCE_PYTHON):
#   sh benches/view_vs_radiance.sh            # RES=100, HOURS=20
#   RES=50 HOURS=10 sh benches/view_vs_radiance.sh
set -eu
cd "$(dirname "$0")/.."
RES=${RES:-100}
HOURS=${HOURS:-20}
PY=${RADIANCE_PYTHON:-python3}
command -v epw2wea > /dev/null || { echo "$0: Radiance not on PATH (docs/radiance.md)" >&2; exit 1; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
epw2wea scenes/weather/oakland.epw "$W/year.wea"
# HOURS daylit hours spread evenly over the year's 4385.
LIST=$("$PY" - "$W/year.wea" "$HOURS" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()[6:]
lit = [l.split() for l in lines if float(l.split()[3]) > 0 or float(l.split()[4]) > 0]
n = int(sys.argv[2])
pick = [lit[(2 * i + 1) * len(lit) // (2 * n)] for i in range(n)]
print(", ".join(f"{int(m)}/{int(d)} {int(float(h))}" for m, d, h, _, _ in pick))
PY
)
DAYLIT=$(awk 'NR > 6 && ($4 > 0 || $5 > 0)' "$W/year.wea" | wc -l)
echo "resolution ${RES}x${RES}, $HOURS of $DAYLIT daylit hours: $LIST"
start=$(date +%s.%N)
OUT="$W/out" KEEP="$W/keep" RES=$RES HOURS="$LIST" RADIANCE_PYTHON="$PY" \
    sh scenes/office/reference/make_view5.sh 2> "$W/log"
total=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN {print b - a}')
grep -v '^stage' "$W/log" | grep -v '^month' | head -5
nsun=$(awk '/^suns/ {print $2}' "$W/log")
echo "hours with direct sun in the sample: $nsun of $HOURS"
echo
echo "mean luminance of each picture (cd/m2), Radiance ${RES}x${RES}:"
cat "$W/out/evalglare.csv"
echo
awk -v res="$RES" -v n="$HOURS" -v daylit="$DAYLIT" -v total="$total" '
BEGIN {
    px = (1000 / res) ^ 2; hr = daylit / n
    # stage: pixel scale, hour scale
    ps["skies"] = 1;  hs["skies"] = hr
    ps["V"] = px;     hs["V"] = 1
    ps["Vd"] = px;    hs["Vd"] = 1
    ps["Dd"] = 1;     hs["Dd"] = 1
    ps["sun_images"] = px; hs["sun_images"] = hr
    ps["dctimestep"] = px; hs["dctimestep"] = hr
    ps["combine"] = px;    hs["combine"] = hr
    ps["evalglare"] = px;  hs["evalglare"] = hr
    printf "%-12s %9s %9s %8s %13s %13s\n", "stage", "wall s", "CPU s", "scale", "scaled wall h", "scaled CPU h"
}
/^stage/ {
    s = $2; t = $3; c = $4; f = ps[s] * hs[s]
    printf "%-12s %9.1f %9.1f %8.0f %13.2f %13.2f\n", s, t, c, f, t * f / 3600, c * f / 3600
    if (s != "evalglare") { sum += t; csum += c; esum += t * f / 3600; cesum += c * f / 3600 }
}
END {
    printf "%-12s %9.1f %9.1f %8s %13.2f %13.2f\n", "recipe", sum, csum, "", esum, cesum
    printf "(wall %.1f s in all; scaled to 1000x1000 and %d daylit hours: pixels x %.0f, hours x %.1f;\n", total, daylit, px, hr
    printf " evalglare left out of the recipe total; Radiance under nice -n 10 on a shared machine)\n"
}' "$W/log"
