#!/bin/sh
# Radiance's three- and five-phase annual illuminance, and three-phase
# view luminance, for scenes/office with the blinds as a Klems BSDF
# (window_blinds_bsdf.rad), made with pyradiance 1.3.1 (Radiance 6.0a):
# put Radiance on PATH first (docs/radiance.md), then run this script
# from this folder (numpy from $RADIANCE_PYTHON, default python3).
# It reuses v.mtx and d.mtx of make_three_phase.sh. Outputs (lux or
# cd/m2 = 179 (.265 R + .670 G + .065 B)):
#   ill3.mtx    dctimestep v.mtx blinds30.xml d.mtx sky: 140 sensors x
#               every 7th hour of the Oakland year (hours 0, 7, 14, ...)
#   ill5.mtx    five-phase V T D S - Vd T Dd Sd + Cds Ssun, same shape
#   view5.csv   the same hours five-phase: view3's image minus the view's
#               direct part (Vd, black room, -ab 1) through T and Dd under
#               Sd, plus the sun: one rtrace -ab 0 per hour of the pixel
#               centres (vwrays) with that hour's MF:6 sun as a light of
#               radiance 1, the real materials and the BSDF window, times
#               the hour's Ssun value
#   view3.csv   record index, mean luminance of the 64x64 fisheye of
#               occupant.vf (all pixels, outside the circle black) for
#               the sun hours listed below, three-phase (vwrays | rfluxmtx
#               view matrix, dctimestep with the same T, D and sky)
# Settings (each run a few minutes on 2 cores):
#   Vd   rfluxmtx -I+ -ab 1 -ad 65536, every material black
#   Dd   rfluxmtx -c 2000 -ab 0, every material black
#   Sd   gendaymtx -d -m 1;  S: gendaymtx -m 1;  Ssun: gendaymtx -5 .533 -m 6
#   Cds  rtrace -I+ -ab 1 -ad $CDS_AD (default 16384) -lw 1e-6 -dc 1 -dt 0 -dj 0 -aa 0, one run per
#        sun (a `light` of radiance 1 1 1, 0.533 degrees), black room and
#        exterior with the BSDF window, as the five-phase tutorial's
#        rcontrib would compute it (rcontrib itself loses the light the
#        BSDF scatters in this build; see below). Only
#        the suns daylight's plan traces: MF:6 patch centres (reinsrc.cal)
#        that occur in Ssun and face the window (Dy < 0); the others are
#        zero in Ssun or give no light through the south window. (Suns due
#        east or west, Dy = +-1.6e-16 as rcalc prints it, fall either way:
#        6 of them differ from daylight's list each way, all grazing the
#        window, where both give no light.)
#   view rfluxmtx -ab 4 -ad 256 -lw 1e-4 -c 16 (vwrays -c 16 -pj .7)
# KEEP=dir keeps the intermediate matrices there. Radiance's five-phase
# pictures of the VIEW_HOURS, kept as fixtures with evalglare's numbers,
# are make_view5.sh's (the same recipe and settings, written as images).
set -eu
for t in oconv rfluxmtx rtrace vwrays gendaymtx dctimestep rcalc cnt xform genbox; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
cd "$(dirname "$0")"
T=${KEEP:-$(mktemp -d)}
mkdir -p "$T"
[ -n "${KEEP:-}" ] || trap 'rm -rf "$T"' EXIT
PY=${RADIANCE_PYTHON:-python3}
EPW=../../weather/oakland.epw
EVERY=7
# Ambient samples of the per-sun rtrace runs (see the Cds notes below).
CDS_AD=${CDS_AD:-16384}
# Sun hours of the view comparison: month/day clock hour (record =
# day-of-year * 24 + hour, EPW hour hour+1).
VIEW_HOURS="1/21 10, 3/21 12, 10/21 11, 11/21 13, 12/21 9, 12/21 15"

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
# Every material black, same names.
awk '/^void /{print "void plastic " $3 "\n0\n0\n5 0 0 0 0 0\n"}' ../materials.mat > "$T/black.mat"
cat > "$T/black.rad" <<R
!xform $T/black.mat
!xform room.rad
!xform desks.rad
!xform exterior.rad
R

# Skies.
nice gendaymtx -m 1 -of $EPW > "$T/s.smx"
nice gendaymtx -d -m 1 -of $EPW > "$T/sd.smx"
nice gendaymtx -5 .533 -d -m 6 -of $EPW > "$T/ssun.smx"

(cd .. && oconv office.rad) > "$T/office.oct"
(cd .. && oconv "$T/black.rad") > "$T/black.oct"

# Vd and Dd.
[ -s "$T/vd.mtx" ] || (cd .. && nice rfluxmtx -I+ -y 140 -ab 1 -ad 65536 -lw 1e-6 -n 2 -faf - "$T/window_in.rad" -i "$T/black.oct" < sensors.pts) > "$T/vd.mtx"
[ -s "$T/dd.mtx" ] || (cd .. && nice rfluxmtx -c 2000 -ab 0 -lw 1e-5 -n 2 -ff "$T/window_out.rad" "$T/sky.rad" -i "$T/black.oct") > "$T/dd.mtx"

# The float matrix reader the Python steps below share (header, then
# float32 RGB; rows from NROWS, or from NCOLS where a header lacks it).
cat > "$T/rmtx.py" <<'PY'
import numpy as np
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
    rows = int(head.get("NROWS", 0)) or data.size // (3 * int(head["NCOLS"]))
    return data.reshape(rows, -1, 3)
PY

# The suns: MF:6 patch centres that occur and face the window.
"$PY" - "$T" <<'PY'
import sys, numpy as np
t = sys.argv[1]
sys.path.insert(0, t)
from rmtx import read
ssun = read(f"{t}/ssun.smx")
occurs = np.nonzero(ssun.max(axis=(1, 2)) > 0)[0]
np.savetxt(f"{t}/occurs.txt", occurs, fmt="%d")
PY
cnt 5185 | rcalc -e MF:6 -f reinsrc.cal -e 'Rbin=recno' -o '${Rbin} ${Dx} ${Dy} ${Dz}' > "$T/dirs.txt"
awk 'NR==FNR{occ[$1]=1; next} ($1 in occ) && $3 < 0 {print}' "$T/occurs.txt" "$T/dirs.txt" > "$T/suns.txt"
echo "suns traced: $(wc -l < "$T/suns.txt") of $(wc -l < "$T/occurs.txt") occurring" >&2
# Cds one sun at a time with rtrace: rcontrib (-V- and -V+ alike) loses
# most of the sunlight that the BSDF window scatters in this build, and
# all of it for suns above about 50 degrees (sun 3800, altitude 50 deg:
# rcontrib -V+ 1.6e-8, rtrace 1.98e-5 summed over the sensors; lowering
# -lw changes nothing). rtrace needs -ad 4096: for the low suns whose
# light through the slats peaks in one Klems patch (patch 1147) it gives
# 0.0120 at -ad 1024, 0.0134 at -ad 1024 -as 0, 0.0143 at -ad 4096 and
# 0.0144 at -ad 16384 -as 0 (lux per unit sun radiance, summed over the
# sensors); for smooth ones (2504) -ad 1024 already agrees with 16384
# within 0.4%. Per sensor the -ad 4096 values still carry noise (the
# five-phase test's 2.65%; about 4 minutes here for the 556 suns), so the
# reference now uses -ad 16384 (about 20 minutes).
(cd .. && oconv "$T/black.rad" window_blinds_bsdf.rad) > "$T/cds_base.oct"
if [ ! -s "$T/cds_rt.txt" ]; then
    : > "$T/cds_rt.part"
    while read -r bin dx dy dz; do
        printf 'void light solar 0 0 3 1 1 1\nsolar source sun 0 0 4 %s %s %s 0.533\n' "$dx" "$dy" "$dz" > "$T/sun1.rad"
        (cd .. && oconv -i "$T/cds_base.oct" "$T/sun1.rad") > "$T/sun1.oct"
        (cd .. && nice rtrace -h -I+ -ab 1 -ad "$CDS_AD" -lw 1e-6 -aa 0 -dc 1 -dt 0 -dj 0 -n 2 "$T/sun1.oct" < sensors.pts) >> "$T/cds_rt.part"
    done < "$T/suns.txt"
    mv "$T/cds_rt.part" "$T/cds_rt.txt"
fi

# Three-phase view matrix of the occupant's fisheye.
RES="-x 64 -y 64"
[ -s "$T/view.mtx" ] || (cd .. && nice vwrays -ff -c 16 -pj .7 $RES -vf occupant.vf | nice rfluxmtx -ffc -c 16 $(vwrays -d $RES -vf occupant.vf) -ab 4 -ad 256 -lw 1e-4 -n 2 - "$T/window_in.rad" -i "$T/office.oct") > "$T/view.mtx"

# Products: dctimestep for every matrix chain, the sun term as its gather.
nice dctimestep -of v.mtx ../blinds30.xml d.mtx "$T/s.smx" > "$T/e3.mtx"
nice dctimestep -of "$T/vd.mtx" ../blinds30.xml "$T/dd.mtx" "$T/sd.smx" > "$T/e3d.mtx"
(cd .. && nice dctimestep -of "$T/view.mtx" blinds30.xml reference/d.mtx "$T/s.smx") > "$T/eview.mtx"

"$PY" - "$T" "$EVERY" "$VIEW_HOURS" <<'PY'
import sys, numpy as np
t, every, view_hours = sys.argv[1], int(sys.argv[2]), sys.argv[3]
sys.path.insert(0, t)
from rmtx import read
lum = np.array([0.265, 0.670, 0.065]) * 179.0
e3 = read(f"{t}/e3.mtx") @ lum          # sensors x hours
e3d = read(f"{t}/e3d.mtx") @ lum
suns = np.loadtxt(f"{t}/suns.txt")[:, 0].astype(int)
# rtrace wrote sensor after sensor for one sun after another.
cds = np.loadtxt(f"{t}/cds_rt.txt").reshape(len(suns), -1, 3).transpose(1, 0, 2)
ssun = read(f"{t}/ssun.smx")            # 5186 x hours x 3
col = {p: j for j, p in enumerate(suns)}
esun = np.zeros_like(e3)
for h in range(ssun.shape[1]):
    p = int(np.argmax(ssun[:, h].max(axis=1)))
    if ssun[p, h].max() > 0 and p in col:
        esun[:, h] = (cds[:, col[p]] * ssun[p, h]) @ lum
e5 = e3 - e3d + esun
keep = np.arange(0, e3.shape[1], every)
def write(name, m, what):
    with open(name, "wb") as f:
        f.write(b"#?RADIANCE\n")
        f.write(f"make_five_phase.sh: {what}\n".encode())
        f.write(f"NROWS={m.shape[0]}\nNCOLS={m.shape[1]}\nNCOMP=1\n".encode())
        f.write(f"FORMAT=float\nBYTEORDER={'LittleEndian' if sys.byteorder == 'little' else 'BigEndian'}\n\n".encode())
        f.write(np.ascontiguousarray(m, dtype=np.float32).tobytes())
write("ill3.mtx", e3[:, keep], f"three-phase lux, sensors x hours 0, {every}, ...")
write("ill5.mtx", e5[:, keep], f"five-phase lux, sensors x hours 0, {every}, ...")
ev = read(f"{t}/eview.mtx") @ lum        # pixels x hours
days = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334]
with open("view3.csv", "w") as f:
    f.write("record,month,day,hour,mean_luminance_cd_m2\n")
    for item in view_hours.split(","):
        md, hour = item.split()
        m, d = map(int, md.split("/"))
        rec = (days[m - 1] + d - 1) * 24 + int(hour)
        f.write(f"{rec},{m},{d},{hour},{ev[:, rec].mean():.3f}\n")
print("annual mean lux: three-phase %.1f, five-phase %.1f, sun term %.1f" % (e3.mean(), e5.mean(), esun.mean()), file=sys.stderr)
PY

# Five-phase view (view5.csv): Vd of the view, and the sun of each hour.
[ -s "$T/viewd.mtx" ] || (cd .. && nice vwrays -ff -c 16 -pj .7 $RES -vf occupant.vf | nice rfluxmtx -ffc -c 16 $(vwrays -d $RES -vf occupant.vf) -ab 1 -ad 256 -lw 1e-4 -n 2 - "$T/window_in.rad" -i "$T/black.oct") > "$T/viewd.mtx"
(cd .. && nice dctimestep -of "$T/viewd.mtx" blinds30.xml "$T/dd.mtx" "$T/sd.smx") > "$T/eviewd.mtx"
"$PY" - "$T" "$VIEW_HOURS" <<'PY'
import sys, numpy as np
t, view_hours = sys.argv[1], sys.argv[2]
days = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334]
with open(f"{t}/ssun.smx", "rb") as f:
    while f.readline().strip() != b"":
        pass
    ssun = np.fromfile(f, dtype=np.float32).reshape(5186, 8760, 3)
dirs = {int(r[0]): r[1:] for r in np.loadtxt(f"{t}/dirs.txt")}
with open(f"{t}/view_suns.txt", "w") as out:
    for item in view_hours.split(","):
        md, hour = item.split()
        m, d = map(int, md.split("/"))
        rec = (days[m - 1] + d - 1) * 24 + int(hour)
        p = int(np.argmax(ssun[:, rec].max(axis=1)))
        if ssun[p, rec].max() <= 0:
            continue  # no direct sun this hour (the sun term is zero)
        r, g, b = ssun[p, rec]
        dx, dy, dz = dirs[p]
        out.write(f"{rec} {p} {dx} {dy} {dz} {r} {g} {b}\n")
PY
(cd .. && oconv office.rad window_blinds_bsdf.rad) > "$T/office_bsdf.oct"
: > "$T/view_cds.txt"
while read -r rec p dx dy dz r g b; do
    printf 'void light solar 0 0 3 1 1 1\nsolar source sun 0 0 4 %s %s %s 0.533\n' "$dx" "$dy" "$dz" > "$T/sunv.rad"
    (cd .. && oconv -i "$T/office_bsdf.oct" "$T/sunv.rad") > "$T/sunv.oct"
    (cd .. && vwrays -ff $RES -vf occupant.vf | nice rtrace -h -ff -ab 0 -dj 0 -dc 1 -dt 0 -lw 1e-6 -n 2 $(vwrays -d $RES -vf occupant.vf) "$T/sunv.oct") > "$T/sunv.flt"
    "$PY" - "$T/sunv.flt" "$rec" "$r" "$g" "$b" >> "$T/view_cds.txt" <<'PY'
import sys, numpy as np
raw = open(sys.argv[1], "rb").read()
# rtrace given -x and -y writes the resolution string first (view5.csv was
# made before this was skipped: its 24 bytes read as two pixels of about
# 1e-19, the sun term's mean 4096 / 4098 of this one's).
if raw.startswith(b"-Y"):
    raw = raw[raw.index(b"\n") + 1:]
v = np.frombuffer(raw, dtype=np.float32).reshape(-1, 3)
rgb = np.array([float(x) for x in sys.argv[3:6]])
# one pixel-mean luminance of the sun term for this hour
print(sys.argv[2], ((v * rgb) @ (np.array([0.265, 0.670, 0.065]) * 179.0)).mean())
PY
done < "$T/view_suns.txt"
"$PY" - "$T" <<'PY'
import sys, numpy as np
t = sys.argv[1]
sys.path.insert(0, t)
from rmtx import read
lum = np.array([0.265, 0.670, 0.065]) * 179.0
sun = {int(a): float(b) for a, b in np.loadtxt(f"{t}/view_cds.txt", ndmin=2)}
ev, evd = read(f"{t}/eview.mtx"), read(f"{t}/eviewd.mtx")
three = {int(l.split(",")[0]): l.strip() for l in open("view3.csv").readlines()[1:]}
for rec in three:
    sun.setdefault(rec, 0.0)
with open("view5.csv", "w") as f:
    f.write("record,month,day,hour,mean_luminance_cd_m2,sun_term_cd_m2\n")
    for rec, line in three.items():
        m3 = (ev[:, rec] @ lum).mean()
        md = (evd[:, rec] @ lum).mean()
        cols = line.split(",")[:4]
        f.write(f"{','.join(cols)},{m3 - md + sun[rec]:.3f},{sun[rec]:.3f}\n")
PY
cat view5.csv >&2
