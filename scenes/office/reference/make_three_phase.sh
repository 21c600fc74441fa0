#!/bin/sh
# Radiance's three-phase matrices for scenes/office with the blinds as a
# Klems BSDF (window_blinds_bsdf.rad), made with pyradiance 1.3.1
# (Radiance 6.0a): put Radiance on PATH first (docs/radiance.md), then
# run this script from this folder. Outputs:
#   v.mtx   rfluxmtx V: 140 sensors x 145 Klems patches (room side)
#   d.mtx   rfluxmtx D: 145 Klems patches (exterior side) x 146 sky bins
# The settings are well above the `high` preset so that Radiance's own
# noise is small next to the 2% tolerance the tests use.
set -eu
for t in oconv rfluxmtx xform genbox; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
cd "$(dirname "$0")"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# The window opening (x 0.5..5.5, z 0.9..2.7 in the y = 0 wall).
cat > "$T/window_in.rad" <<'R'
#@rfluxmtx h=kf u=+Z
void glow window_glow 0 0 4 1 1 1 0
window_glow polygon window_in 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9
R
# The sender is the same polygon, facing the room: rfluxmtx sends a
# sender's rays out of its back (checked: with the normal facing out the
# rays go into the room and D comes out near zero). Its Klems frame is
# right-handed (h=kf): with the tutorial's h=-kf the rows come out
# mirrored east-west against the BSDF's own incident directions (V T D
# then disagrees with paths traced through the BSDF material by 30% for
# an off-centre sensor under an eastern sky; see
# crates/trace/tests/three_phase.rs), while h=kf agrees.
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
(cd .. && oconv office.rad) > "$T/office.oct"
[ -n "${SKIP_V:-}" ] || (cd .. && rfluxmtx -I+ -y 140 -ab 5 -ad 262144 -lw 1e-6 -n 2 -faf - "$T/window_in.rad" -i "$T/office.oct" < sensors.pts) > v.mtx
[ -n "${SKIP_D:-}" ] || (cd .. && rfluxmtx -c 2000 -ab 2 -lw 1e-5 -n 2 -ff "$T/window_out.rad" "$T/sky.rad" -i "$T/office.oct") > d.mtx
