#!/bin/sh
# Radiance's five-phase images of the occupant's view (occupant.vf, the
# angular fisheye) of scenes/office with the blinds as a Klems BSDF, for
# the sun hours of make_five_phase.sh (VIEW_HOURS), made with pyradiance
# 1.3.1 (Radiance 6.0a; evalglare 3.06): put Radiance on PATH first
# (docs/radiance.md), then run this script from anywhere (numpy from
# $RADIANCE_PYTHON, default python3). The recipe and settings are
# make_five_phase.sh's view part, kept as pictures:
#   image = V T D S - Vd T Dd Sd + Cds Ssun
#   V    vwrays -c 16 -pj .7 | rfluxmtx -ab 4 -ad 256 -lw 1e-4 (office.oct)
#   Vd   the same rays, -ab 1, every material black
#   D    d.mtx of make_three_phase.sh;  Dd: rfluxmtx -c 2000 -ab 0, black
#   S    gendaymtx -m 1;  Sd: gendaymtx -d -m 1;  Ssun: gendaymtx -5 .533 -d -m 6
#   Cds  one rtrace -ab 0 per hour of the same pixel rays (vwrays -c 16
#        -pj .7, averaged per pixel; make_five_phase.sh's view5.csv traces
#        pixel centres) with that hour's MF:6 sun as a light of radiance 1
#        (0.533 degrees), the real materials and the BSDF window, times the
#        hour's Ssun value; every hour's sun, also one behind the window's
#        plane, which daylight leaves out (benches/results/view_full_size.md:
#        Radiance lights the window's pixels for it; none of the default
#        hours has one)
#   dctimestep for the two matrix chains, the sum per pixel with numpy.
# The skies are made from the hours' lines of the Oakland year's .wea
# (epw2wea), so every product has one column per hour.
# Outputs, in OUT (default view5/ beside this script):
#   occupant_MMDD_HHMM.hdr  one RGBE picture per hour (RES x RES, default
#                           64), with the VIEW= line of occupant.vf
#   evalglare.csv           month,day,hour,mean luminance (cd/m2, 179 x
#                           (.265 R + .670 G + .065 B), all pixels),
#                           evalglare -d's dgp and E_v of each picture
# RES=n and HOURS="m/d h, ..." change the size and hours (the fixtures use
# the defaults); KEEP=dir keeps (and reuses) the intermediate files. Each
# stage's wall and CPU (user + sys of its processes) time is printed to
# stderr as "stage NAME WALL CPU" in seconds
# (benches/view_vs_radiance.sh reads them). Radiance runs under nice -n 10.
set -eu
for t in oconv rfluxmtx rtrace vwrays gendaymtx dctimestep epw2wea pvalue getinfo evalglare cnt rcalc; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
cd "$(dirname "$0")"
REF=$(pwd)
OUT=${OUT:-$REF/view5}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
T=${KEEP:-$(mktemp -d)}
mkdir -p "$T"
T=$(cd "$T" && pwd)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$T"' EXIT
PY=${RADIANCE_PYTHON:-python3}
NICE="nice -n 10"
RES_N=${RES:-64}
RES="-x $RES_N -y $RES_N"
HOURS=${HOURS:-"1/21 10, 3/21 12, 10/21 11, 11/21 13, 12/21 9, 12/21 15"}
VF=$REF/../occupant.vf

now() { date +%s.%N; }
# `times` in this shell (not in a subshell) gives the children's CPU time.
mark() { times > "$T/times0"; }
stage() {
    times > "$T/times1"
    awk -v a="$2" -v b="$(now)" -v n="$1" '
        function sec(x) { split(x, p, "m"); return p[1] * 60 + substr(p[2], 1, length(p[2]) - 1) }
        FNR == 2 { c[FILENAME == ARGV[1]] = sec($1) + sec($2) }
        END { printf "stage %s %.1f %.1f\n", n, b - a, c[0] - c[1] }' "$T/times0" "$T/times1" >&2
}

cat > "$T/window_in.rad" <<'R'
#@rfluxmtx h=kf u=+Z
void glow window_glow 0 0 4 1 1 1 0
window_glow polygon window_in 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9
R
cat > "$T/window_out.rad" <<'R'
#@rfluxmtx h=kf u=+Z
void polygon window_out 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9
R
cat > "$T/sky.rad" <<'R'
#@rfluxmtx h=u u=+Y
void glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
#@rfluxmtx h=r1 u=+Y
void glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
R
awk '/^void /{print "void plastic " $3 "\n0\n0\n5 0 0 0 0 0\n"}' ../materials.mat > "$T/black.mat"
cat > "$T/black.rad" <<R
!xform $T/black.mat
!xform room.rad
!xform desks.rad
!xform exterior.rad
R
(cd .. && oconv office.rad) > "$T/office.oct"
(cd .. && oconv "$T/black.rad") > "$T/black.oct"
(cd .. && oconv office.rad window_blinds_bsdf.rad) > "$T/office_bsdf.oct"

# The hours' lines of the year (record = day-of-year * 24 + clock hour).
epw2wea ../../weather/oakland.epw "$T/year.wea"
"$PY" - "$T" "$HOURS" <<'PY'
import sys
t, hours = sys.argv[1], sys.argv[2]
days = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334]
lines = open(f"{t}/year.wea").read().splitlines()
with open(f"{t}/hours.wea", "w") as w, open(f"{t}/hours.txt", "w") as h:
    w.write("\n".join(lines[:6]) + "\n")
    for item in hours.split(","):
        md, hour = item.split()
        m, d = map(int, md.split("/"))
        rec = (days[m - 1] + d - 1) * 24 + int(hour)
        w.write(lines[6 + rec] + "\n")
        h.write(f"{rec} {m} {d} {hour}\n")
PY
NH=$(wc -l < "$T/hours.txt")

s=$(now); mark
$NICE gendaymtx -of -m 1 "$T/hours.wea" > "$T/s.smx"
$NICE gendaymtx -of -d -m 1 "$T/hours.wea" > "$T/sd.smx"
$NICE gendaymtx -of -5 .533 -d -m 6 "$T/hours.wea" > "$T/ssun.smx"
stage skies "$s"

s=$(now); mark
if [ ! -s "$T/view.mtx" ]; then
    (cd .. && $NICE vwrays -ff -c 16 -pj .7 $RES -vf "$VF" | $NICE rfluxmtx -ffc -c 16 $(vwrays -d $RES -vf "$VF") -ab 4 -ad 256 -lw 1e-4 -n 2 - "$T/window_in.rad" -i "$T/office.oct") > "$T/view.part"
    mv "$T/view.part" "$T/view.mtx"
fi
stage V "$s"

s=$(now); mark
if [ ! -s "$T/viewd.mtx" ]; then
    (cd .. && $NICE vwrays -ff -c 16 -pj .7 $RES -vf "$VF" | $NICE rfluxmtx -ffc -c 16 $(vwrays -d $RES -vf "$VF") -ab 1 -ad 256 -lw 1e-4 -n 2 - "$T/window_in.rad" -i "$T/black.oct") > "$T/viewd.part"
    mv "$T/viewd.part" "$T/viewd.mtx"
fi
stage Vd "$s"

s=$(now); mark
if [ ! -s "$T/dd.mtx" ]; then
    (cd .. && $NICE rfluxmtx -c 2000 -ab 0 -lw 1e-5 -n 2 -ff "$T/window_out.rad" "$T/sky.rad" -i "$T/black.oct") > "$T/dd.part"
    mv "$T/dd.part" "$T/dd.mtx"
fi
stage Dd "$s"

# The sun of each hour: the MF:6 patch Ssun lights (one a column).
cnt 5185 | rcalc -e MF:6 -f reinsrc.cal -e 'Rbin=recno' -o '${Rbin} ${Dx} ${Dy} ${Dz}' > "$T/dirs.txt"
"$PY" - "$T" <<'PY'
import sys, numpy as np
t = sys.argv[1]
with open(f"{t}/ssun.smx", "rb") as f:
    head = {}
    while True:
        line = f.readline()
        if line.strip() == b"":
            break
        if b"=" in line:
            k, v = line.decode().strip().split("=", 1)
            head[k] = v
    ssun = np.fromfile(f, dtype=np.float32).reshape(5186, -1, 3)
dirs = {int(r[0]): r[1:] for r in np.loadtxt(f"{t}/dirs.txt")}
with open(f"{t}/suns.txt", "w") as out:
    for j, line in enumerate(open(f"{t}/hours.txt")):
        p = int(np.argmax(ssun[:, j].max(axis=1)))
        if ssun[p, j].max() <= 0:
            continue  # no direct sun this hour (the sun term is zero)
        dx, dy, dz = dirs[p]
        r, g, b = ssun[p, j]
        out.write(f"{j} {dx} {dy} {dz} {r} {g} {b}\n")
PY
s=$(now); mark
while read -r j dx dy dz r g b; do
    [ -s "$T/sun_$j.flt" ] && continue
    printf 'void light solar 0 0 3 1 1 1\nsolar source sun 0 0 4 %s %s %s 0.533\n' "$dx" "$dy" "$dz" > "$T/sunv.rad"
    (cd .. && oconv -i "$T/office_bsdf.oct" "$T/sunv.rad") > "$T/sunv.oct"
    (cd .. && vwrays -ff -c 16 -pj .7 $RES -vf "$VF" | $NICE rtrace -h -ff -ab 0 -dj 0 -dc 1 -dt 0 -lw 1e-6 -n 2 "$T/sunv.oct") > "$T/sun_$j.part"
    mv "$T/sun_$j.part" "$T/sun_$j.flt"
done < "$T/suns.txt"
stage sun_images "$s"
echo "suns $(wc -l < "$T/suns.txt") hours $NH pixels $((RES_N * RES_N))" >&2

s=$(now); mark
(cd .. && $NICE dctimestep -of "$T/view.mtx" blinds30.xml reference/d.mtx "$T/s.smx") > "$T/eview.mtx"
(cd .. && $NICE dctimestep -of "$T/viewd.mtx" blinds30.xml "$T/dd.mtx" "$T/sd.smx") > "$T/eviewd.mtx"
stage dctimestep "$s"

# The combination, one float picture per hour, then RGBE with the view.
s=$(now); mark
"$PY" - "$T" "$RES_N" <<'PY'
import sys, numpy as np
t, n = sys.argv[1], int(sys.argv[2])
def read(path):
    with open(path, "rb") as f:
        head = {}
        while True:
            line = f.readline()
            if line.strip() == b"":
                break
            if b"=" in line:
                k, v = line.decode().strip().split("=", 1)
                head[k] = v
        data = np.fromfile(f, dtype=np.float32)
    return data.reshape(n * n, -1, 3)
ev, evd = read(f"{t}/eview.mtx"), read(f"{t}/eviewd.mtx")
sun = {}
for row in np.loadtxt(f"{t}/suns.txt", ndmin=2):
    j = int(row[0])
    # 16 jittered rays a pixel, as the view matrices' (-c 16 -pj .7).
    pic = np.fromfile(f"{t}/sun_{j}.flt", dtype=np.float32).reshape(n * n, 16, 3).mean(axis=1)
    sun[j] = pic * row[4:7]
for j in range(ev.shape[1]):
    pic = ev[:, j] - evd[:, j] + sun.get(j, 0.0)
    np.ascontiguousarray(pic, dtype=np.float32).tofile(f"{t}/hour_{j}.flt")
PY
VIEW="VIEW=$(sed 's/^rview//' "$VF")"
j=0
while read -r rec m d hour; do
    name=$(printf 'occupant_%02d%02d_%02d00.hdr' "$m" "$d" "$hour")
    pvalue -r -h -H -df -y "$RES_N" +x "$RES_N" "$T/hour_$j.flt" |
        getinfo -a "$VIEW" > "$OUT/$name"
    j=$((j + 1))
done < "$T/hours.txt"
stage combine "$s"
s=$(now); mark
echo "month,day,hour,mean_luminance_cd_m2,evalglare_dgp,evalglare_ev_lux" > "$OUT/evalglare.csv.part"
j=0
while read -r rec m d hour; do
    name=$(printf 'occupant_%02d%02d_%02d00.hdr' "$m" "$d" "$hour")
    mean=$(pvalue -h -H -b -d "$OUT/$name" | awk '{s += $1; n++} END {printf "%.3f", 179 * s / n}')
    # evalglare -d: "dgp,av_lum,E_v,...: values" (the VIEW from the header).
    glare=$(evalglare -d "$OUT/$name" 2>/dev/null | awk -F': ' '/^dgp/ {split($2, v, " "); print v[1] "," v[3]}')
    echo "$m,$d,$hour,$mean,$glare" >> "$OUT/evalglare.csv.part"
    j=$((j + 1))
done < "$T/hours.txt"
mv "$OUT/evalglare.csv.part" "$OUT/evalglare.csv"
stage evalglare "$s"
cat "$OUT/evalglare.csv" >&2
