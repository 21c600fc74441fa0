#!/bin/sh
# Side-by-side timing of `daylight sky` and Radiance's gendaymtx 6.0a for a
# full year (Oakland, 8760 steps) at MF:6, interleaved, output to /dev/null,
# plus a checksum of each program's matrix data (header excluded) as the
# correctness column. Needs gendaymtx on PATH (docs/radiance.md) and a
# release build (cargo build --release -p daylight-cli). Run from the
# repository root:
#   sh crates/sky/benches/results/sky_timing.sh [rounds]
set -eu
for t in gendaymtx; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
ROUNDS=${1:-3}
OURS=target/release/daylight
W=crates/sky/tests/fixtures/oak.wea
datasum() { python3 -c "
import sys, hashlib
b = sys.stdin.buffer.read(); print(hashlib.sha256(b[b.index(b'\n\n') + 2:]).hexdigest()[:16])"; }
t() { /usr/bin/time -f "%e %U %S" "$@" 2>&1 > /dev/null | tail -1; }
for kind in "full:-of -m 6" "sun-only:-of -m 6 -5 .533 -d" "full-ascii:-m 6"; do
    name=${kind%%:*}; opts=${kind#*:}
    r=1; [ "$name" = full-ascii ] && r=1 || r=$ROUNDS
    i=0
    while [ $i -lt $r ]; do
        echo "$name gendaymtx $(t gendaymtx $opts $W)"
        echo "$name daylight  $(t $OURS sky $opts $W)"
        i=$((i + 1))
    done
    echo "$name checksum gendaymtx $(gendaymtx $opts $W 2> /dev/null | datasum)"
    echo "$name checksum daylight  $($OURS sky $opts $W 2> /dev/null | datasum)"
done
