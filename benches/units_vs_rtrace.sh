#!/usr/bin/env bash
# Radiance's own answer to "does the unit change the result?" (issue 22):
# the office (scenes/office, the window as the blinds30 Klems BSDF) in metres
# and in millimetres (`!xform -s 1000` of the scene files, the sensors
# scaled the same), under the CIE clear sky of 21 March at noon in Oakland
# (gensky), at 7 of its desks (every 20th line of sensors.pts, the desks
# tests/hard_cases.rs uses): rtrace -I -ab 3 -ad 4096 illuminance in lux,
# each sensor and the mean. Needs Radiance on PATH (docs/radiance.md).
# Usage: benches/units_vs_rtrace.sh
set -euo pipefail
cd "$(dirname "$0")/../scenes/office"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/sky.rad" <<SKY
!gensky 3 21 12 +s -a 37.72 -o 122.22 -m 120
skyfunc glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
skyfunc glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
SKY
for s in 1 1000; do
    printf '!xform -s %s office.rad\n!xform -s %s window_blinds_bsdf.rad\n' "$s" "$s" > "$tmp/scene$s.rad"
    oconv "$tmp/sky.rad" "$tmp/scene$s.rad" > "$tmp/office$s.oct"
    awk -v s="$s" 'NR % 20 == 1 { print $1 * s, $2 * s, $3 * s, $4, $5, $6 }' sensors.pts \
        | rtrace -h -I -ab 3 -ad 4096 -as 2048 -lw 1e-4 "$tmp/office$s.oct" \
        | rcalc -e '$1 = 179 * (0.265 * $1 + 0.670 * $2 + 0.065 * $3)' > "$tmp/lux$s.txt"
    printf 'scale %s: lux' "$s"
    tr '\n' ' ' < "$tmp/lux$s.txt"
    awk '{ t += $1 } END { printf "| mean %.1f\n", t / NR }' "$tmp/lux$s.txt"
done
