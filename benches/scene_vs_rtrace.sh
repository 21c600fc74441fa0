#!/bin/sh
# rtrace on the benchmark terrain of crates/accel/benches/bvh.rs: the same
# 707 x 707 x 2 triangles (as Radiance polygons) and the same 100,000 rays.
# Prints oconv and rtrace times, the hit count and the sum of hit distances.
# Needs Radiance on PATH (docs/radiance.md) and python3. Usage: benches/scene_vs_rtrace.sh [workdir]
set -e
for t in oconv rtrace; do
    command -v "$t" > /dev/null || { echo "$0: $t not on PATH: put Radiance on PATH first (docs/radiance.md)" >&2; exit 1; }
done
w=${1:-target/bench-scene}
mkdir -p "$w"
python3 - "$w" <<'PY'
import math, sys
w = sys.argv[1]
N = 707
s = 100.0 / N
def h(x, y):
    return 2.0 * math.sin(0.3 * x) * math.cos(0.2 * y) + 0.5 * math.sin(1.1 * x + 0.7 * y)
def p(i, j):
    x, y = i * s, j * s
    return (x, y, h(x, y))
with open(w + "/terrain.rad", "w") as f:
    f.write("void plastic ground\n0\n0\n5 .2 .2 .2 0 0\n")
    k = 0
    for j in range(N):
        for i in range(N):
            for t in ((p(i, j), p(i + 1, j), p(i + 1, j + 1)), (p(i, j), p(i + 1, j + 1), p(i, j + 1))):
                f.write("ground polygon t%d\n0\n0\n9 %s\n" % (k, " ".join("%.17g" % c for v in t for c in v)))
                k += 1
M = (1 << 64) - 1
def sm(x):
    x = (x + 0x9E3779B97F4A7C15) & M
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M
    x ^= x >> 31
    return (x >> 11) / float(1 << 53)
with open(w + "/rays.txt", "w") as f:
    for i in range(100000):
        u = [sm(8 * i + k) for k in range(4)]
        d = [u[2] * 0.5 - 0.25, u[3] * 0.5 - 0.25, -1.0]
        l = math.sqrt(d[0] * d[0] + d[1] * d[1] + 1.0)
        f.write("%.17g %.17g 10 %.17g %.17g %.17g\n" % (10 + 80 * u[0], 10 + 80 * u[1], d[0] / l, d[1] / l, d[2] / l))
PY
cd "$w"
/usr/bin/time -f "oconv: %e s" oconv terrain.rad > terrain.oct
/usr/bin/time -f "rtrace: %e s" rtrace -h -ab 0 -oL terrain.oct < rays.txt > hits.txt
awk '$1 < 1e9 {n++; s += $1} END {printf "rtrace: %d hits, sum of t %.6e\n", n, s}' hits.txt
