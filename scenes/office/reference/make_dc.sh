#!/bin/sh
# Radiance's daylight coefficients for the DC test (crates/trace/tests/
# radiance.rs): the two-phase office (the blinds as geometry), 192 sensors
# on a 16 x 12 grid at desk height (grid192.pts, written here), the ground +
# Reinhart MF:1 bins (reinhartb.cal through rfluxmtx, h=u and h=r1 u=+Y),
# rfluxmtx -I+ -ab 4 -ad 524288 -lw 1e-6: its own noise is about 0.65% of
# annual illuminance (1.3% at -ad 131072, benches/results/trace_vs_radiance.md).
# About 10 minutes on 2 cores. Run from this folder, with Radiance on
# PATH (docs/radiance.md): sh make_dc.sh
set -e
for t in oconv rfluxmtx xform genbox; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
awk 'BEGIN { for (i = 0; i < 16; i++) for (j = 0; j < 12; j++)
    printf "%.4f %.4f 0.8 0 0 1\n", 0.25 + 5.5 * i / 15, 0.3 + 7.4 * j / 11 }' > grid192.pts
cat > "$T/sky.rad" <<'R'
#@rfluxmtx h=u u=+Y
void glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
#@rfluxmtx h=r1 u=+Y
void glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
R
(cd .. && oconv office.rad window_blinds_geometry.rad) > "$T/office2.oct"
(cd .. && rfluxmtx -I+ -y 192 -ab 4 -ad 524288 -lw 1e-6 -n 2 -faf - "$T/sky.rad" \
    -i "$T/office2.oct" < reference/grid192.pts) > "$T/dc.mtx"
mv "$T/dc.mtx" dc192.mtx
