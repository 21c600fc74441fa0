#!/usr/bin/env bash
# Side-by-side file-to-file timing of `daylight timestep` and Radiance's
# dctimestep on the same float inputs: DC(1000 x 146) . S(146 x 8760), float
# output, 5 interleaved runs each; prints each wall time and the medians,
# and checks that both outputs hold the same numbers.
# Needs dctimestep on PATH (docs/radiance.md) and numpy in RADIANCE_PYTHON
# (default python3). From the repository root:
#   eval "$(sh tools/radiance-env.sh)"; cargo build --release
#   benches/timestep_vs_dctimestep.sh
set -euo pipefail
for t in dctimestep; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
PY=${RADIANCE_PYTHON:-python3}
DAYLIGHT=${DAYLIGHT:-target/release/daylight}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Inputs as the bench harness makes them (deterministic), written once.
"$PY" - "$work" <<'PY'
import sys, numpy as np
d = sys.argv[1]; rng = np.random.default_rng(1)
def w(name, a):
    r, c, _ = a.shape
    with open(f"{d}/{name}", "wb") as f:
        f.write(f"#?RADIANCE\nNROWS={r}\nNCOLS={c}\nNCOMP=3\nBigEndian=0\nFORMAT=float\n\n".encode())
        f.write(a.astype("<f4").tobytes())
w("dc.mtx", 10 ** rng.uniform(-6, -1, (1000, 146, 3)))
s = rng.uniform(1, 50, (146, 8760, 3)); h = np.arange(8760) % 24
s[:, (h < 6) | (h >= 18), :] = 0
w("sky.mtx", s)
PY
ours=(); theirs=()
for i in 1 2 3 4 5; do
  t0=$(date +%s.%N); "$DAYLIGHT" timestep "$work/dc.mtx" "$work/sky.mtx" -o "$work/ours.mtx" --format float --backend cpu; t1=$(date +%s.%N)
  dctimestep -of "$work/dc.mtx" "$work/sky.mtx" > "$work/theirs.mtx"; t2=$(date +%s.%N)
  ours+=("$(echo "$t1 - $t0" | bc)"); theirs+=("$(echo "$t2 - $t1" | bc)")
done
med() { printf '%s\n' "$@" | sort -g | sed -n 3p; }
echo "daylight timestep: ${ours[*]} s (median $(med "${ours[@]}"))"
echo "dctimestep:        ${theirs[*]} s (median $(med "${theirs[@]}"))"
echo "speed-up (medians): $(echo "scale=1; $(med "${theirs[@]}") / $(med "${ours[@]}")" | bc)x"
"$PY" - "$work" <<'PY'
import sys, numpy as np
d = sys.argv[1]
def r(p):
    b = open(p, "rb").read(); h, data = b.split(b"\n\n", 1)
    return np.frombuffer(data, "<f4")
a, b = r(f"{d}/ours.mtx"), r(f"{d}/theirs.mtx")
print("outputs: %d values, max |ours - dctimestep| / max %.2e" % (a.size, np.abs(a - b).max() / np.abs(b).max()))
PY
