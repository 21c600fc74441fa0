#!/usr/bin/env python3
"""Time to reach a given error: our V (CPU tracer) against rfluxmtx on the
office's 140 sensors, side by side in one run.

Each rung traces V at -ad N (ours: `daylight matrix view`; Radiance:
`rfluxmtx -I+ ... -ad N` with the window as an h=kf receiver), chains it
with the same D, T and sky (Radiance's reference D, blinds30.xml, a year of
Oakland skies from `daylight sky`) and measures the relative RMSE of annual
illuminance against the converged reference (rfluxmtx -ad 262144,
scenes/office/reference/v.mtx, a separate run). Needs Radiance on PATH
(eval "$(../shared/tools/radiance-oracle.sh)") and numpy.

Usage: python3 benches/trace_vs_radiance.py [--ad 1024 4096 16384 65536]
"""
import argparse, os, subprocess, sys, tempfile, time
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OFFICE = os.path.join(ROOT, "scenes/office")
DL = os.path.join(ROOT, "target/release/daylight")

def read(p):
    b = open(p, "rb").read()
    i = b.index(b"\n\n")
    kv = dict(l.split("=", 1) for l in b[:i].decode(errors="replace").splitlines() if "=" in l)
    r, c, n = int(kv["NROWS"]), int(kv["NCOLS"]), int(kv.get("NCOMP", "3"))
    fmt = kv["FORMAT"].strip()
    if fmt == "ascii":
        a = np.array(b[i + 2:].split(), dtype=float)
    else:
        a = np.frombuffer(b[i + 2:], dtype="<f4" if fmt == "float" else "<f8").astype(float)
    return a.reshape(r, c, n)

def lux(a):
    return 179 * (0.265 * a[..., 0] + 0.670 * a[..., 1] + 0.065 * a[..., 2])

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ad", type=int, nargs="+", default=[1024, 4096, 16384, 65536])
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    sky = os.path.join(tmp, "sky.smx")
    subprocess.run([DL, "sky", os.path.join(ROOT, "scenes/demo-room/oakland.epw"), "-o", "f",
                    "--output", sky], check=True, stderr=subprocess.DEVNULL)
    S = read(sky)
    T = read(subprocess_out([DL, "bsdf", "klems", os.path.join(OFFICE, "blinds30.xml"),
                             "-o", os.path.join(tmp, "t.mtx")], os.path.join(tmp, "t.mtx")))
    D = read(os.path.join(OFFICE, "reference/d.mtx"))
    def annual(V):
        out = np.zeros((V.shape[0], S.shape[1]))
        w = [0.265, 0.670, 0.065]
        for c in range(3):
            out += 179 * w[c] * (V[..., c] @ (T[..., c] @ (D[..., c] @ S[..., c])))
        return out
    ref = annual(read(os.path.join(OFFICE, "reference/v.mtx")))
    def rmse(V):
        e = annual(V)
        return np.sqrt(((e - ref) ** 2).sum() / (ref ** 2).sum())
    # Radiance's receiver and octree, as make_three_phase.sh.
    rec = os.path.join(tmp, "window_in.rad")
    open(rec, "w").write("#@rfluxmtx h=kf u=+Z\nvoid glow window_glow 0 0 4 1 1 1 0\n"
                         "window_glow polygon window_in 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9\n")
    oct_ = os.path.join(tmp, "office.oct")
    with open(oct_, "wb") as f:
        subprocess.run(["oconv", "office.rad"], cwd=OFFICE, stdout=f, check=True)
    print("| tool | -ad | seconds | paths/s | relative RMSE of annual illuminance |")
    print("|---|---|---|---|---|")
    for ad in args.ad:
        out = os.path.join(tmp, f"v_ours_{ad}.mtx")
        t0 = time.time()
        subprocess.run([DL, "matrix", "view", "--sensors", "sensors.pts", "--ab", "5", "--ad", str(ad),
                        "--lw", "1e-6", "-o", out, "office.rad", "window_blinds_bsdf.rad"],
                       cwd=OFFICE, check=True, stderr=subprocess.DEVNULL)
        t = time.time() - t0
        print(f"| daylight (CPU) | {ad} | {t:.2f} | {140 * ad / t:.3g} | {rmse(read(out)):.4f} |", flush=True)
        out = os.path.join(tmp, f"v_rad_{ad}.mtx")
        t0 = time.time()
        with open(os.path.join(OFFICE, "sensors.pts")) as pts, open(out, "wb") as f:
            subprocess.run(["rfluxmtx", "-I+", "-y", "140", "-ab", "5", "-ad", str(ad), "-lw", "1e-6",
                            "-n", "2", "-faf", "-", rec, "-i", oct_], cwd=OFFICE, stdin=pts, stdout=f,
                           check=True, stderr=subprocess.DEVNULL)
        t = time.time() - t0
        print(f"| rfluxmtx -n 2 | {ad} | {t:.2f} | {140 * ad / t:.3g} | {rmse(read(out)):.4f} |", flush=True)

def subprocess_out(cmd, path):
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    return path

if __name__ == "__main__":
    main()
