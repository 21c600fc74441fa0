#!/usr/bin/env python3
"""Time pyradiance.bsdf.query (Radiance 6.0a) on the same 10,000 pairs as
benches/eval.rs and print evaluations per second and the checksum.

    "$RADIANCE_PYTHON" benches/pyradiance_query.py   # pyradiance 1.3.1: docs/radiance.md
"""
import gzip, os, sys, time

try:
    import pyradiance.bsdf as bsdf
except ImportError:
    sys.exit("pyradiance_query.py: needs pyradiance 1.3.1: run it with the Python of docs/radiance.md")

here = os.path.dirname(os.path.abspath(__file__))
fx = os.path.join(here, "..", "tests", "fixtures")
sd = bsdf.load_file(os.path.join(fx, "blinds_20deg_t45_tensortree4.xml"))
rows = [list(map(float, l.split())) for l in gzip.open(os.path.join(fx, "blinds_20deg_t45_tensortree4.query.txt.gz"), "rt") if not l.startswith("#")]
best = 1e9
for rep in range(5):
    t0 = time.perf_counter()
    s = 0.0
    for r in rows:
        s += bsdf.query(sd, r[0], r[1], r[2], r[3])[1]
    best = min(best, time.perf_counter() - t0)
print("pyradiance query: %d pairs in %.4f s = %.0f evals/s, checksum %.6f" % (len(rows), best, len(rows) / best, s))
n = 0
t0 = time.perf_counter()
for r in rows[:100]:
    n += len(bsdf.sample(sd, r[0], r[1], 100, 15))
dt = time.perf_counter() - t0
print("pyradiance sample: %d samples in %.4f s = %.0f samples/s" % (n, dt, n / dt))
