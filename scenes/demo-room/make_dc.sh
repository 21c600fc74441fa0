#!/usr/bin/env bash
# Makes dc.mtx (12 sensors x 146: ground + Reinhart MF:1 sky patches, converged:
# -ad 65536, about 0.6% noise in annual illuminance) with
# Radiance's rcontrib, and radiance_ill.mtx under the sky of Radiance's test
# weather (21 March, 21 June, 21 December in Mountain View):
# tests/fixtures/radiance/sky.smx, gendaymtx -m 1 of
# crates/sky/tests/fixtures/test.wea. Run from this folder, with Radiance
# on PATH (docs/radiance.md).
set -euo pipefail
for t in oconv rcontrib gendaymtx dctimestep rmtxop; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
oconv sky.rad room.rad > room.oct
rcontrib -I+ -ab 4 -ad 65536 -lw 1e-6 -faa -y 12 \
  -bn 1 -b 'if(-Dz,0,-1)' -m groundglow \
  -e MF:1 -f reinhartb.cal -b rbin -bn Nrbins -m skyglow \
  room.oct < sensors.pts > dc.mtx
rm -f room.oct
# Radiance's two-phase result for the test weather, the reference of
# tests/run.rs: illuminance in lux, one row per sensor, one column per step.
dctimestep dc.mtx ../../tests/fixtures/radiance/sky.smx | rmtxop -fa -c 47.435 119.93 11.635 - > radiance_ill.mtx
