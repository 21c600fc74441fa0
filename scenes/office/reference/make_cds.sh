#!/bin/sh
# Radiance's sun coefficients for the Cds test (crates/trace/tests/
# radiance.rs): the two-phase office (the blinds as geometry) with every
# plastic black (the glass kept), the 192 sensors of grid192.pts (make_dc.sh
# writes it), one sun per Reinhart MF:1 patch centre (145, 0.533-degree
# disks, in reinhartb.cal's order: checked below), rcontrib -I+ -ab 0 -dc 1
# -dt 0 -dj 1 with 8192 jittered shadow rays per sun (each sensor fed 8192
# times: rcontrib -c sums that many rays per record). reinhartb.cal bins no
# ground: the output has 145 columns. About a minute on 2 cores. Run from this
# folder, with Radiance on PATH (docs/radiance.md): sh make_cds.sh
set -e
for t in oconv rcontrib rcalc xform genbox; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
awk 'BEGIN { split("30 30 24 24 18 12 6", n, " "); rah = 3.14159265358979 / 2 / 7.5
    for (row = 0; row < 7; row++) for (c = 0; c < n[row + 1]; c++) {
        alt = (row + 0.5) * rah; az = 2 * 3.14159265358979 * c / n[row + 1]
        printf "%.9f %.9f %.9f\n", sin(az) * cos(alt), cos(az) * cos(alt), sin(alt) }
    print "0 0 1" }' > "$T/dirs.txt"
rcalc -f reinhartb.cal -e MF:1 -e 'Dx=$1;Dy=$2;Dz=$3' -o '${rbin}' "$T/dirs.txt" |
    awk '$1 != NR - 1 { print "sun " NR " lands in bin " $1; bad = 1 } END { exit bad }'
{ echo "void light solar 0 0 3 1e6 1e6 1e6"
  awk '{ printf "solar source sun%d 0 0 4 %s %s %s 0.533\n", NR - 1, $1, $2, $3 }' "$T/dirs.txt"
} > "$T/suns.rad"
awk '/^void plastic/ { print "void plastic " $3 " 0 0 5 0 0 0 0 0"; skip = 3; next }
     skip > 0 { skip--; next } { print }' ../materials.mat > "$T/black.mat"
(cd .. && oconv "$T/black.mat" room.rad desks.rad exterior.rad window_blinds_geometry.rad "$T/suns.rad") > "$T/black.oct"
awk '{ for (i = 0; i < 8192; i++) print }' grid192.pts > "$T/grid_x8192.pts"
(cd .. && rcontrib -I+ -faf -n 2 -y 192 -ab 0 -dc 1 -dt 0 -dj 1 -c 8192 \
    -f reinhartb.cal -e MF:1 -b rbin -bn Nrbins -m solar "$T/black.oct" < "$T/grid_x8192.pts") > "$T/cds.mtx"
mv "$T/cds.mtx" cds192.mtx
