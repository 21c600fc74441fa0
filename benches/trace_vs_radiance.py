#!/usr/bin/env python3
"""Time to reach a given error: our tracer (CPU) against Radiance, side by
side in one run, for the view matrix V (`--matrix view`, the default) or
the daylight coefficients DC (`--matrix dc`).

DC: 192 sensors on a 16 x 12 grid at desk height over the office floor,
the two-phase office (the blinds modelled as geometry,
window_blinds_geometry.rad), ours `daylight matrix dc` against `rfluxmtx
-I+` with a ground + Reinhart MF:1 sky receiver (the same bins), both -ab 4
-lw 1e-6; the error is the relative RMSE of annual illuminance DC . S
against Radiance's own run at --ref-ad (default 131072), traced first.

Each rung traces V at -ad N (ours: `daylight matrix view`; Radiance:
`rfluxmtx -I+ ... -ad N` with the window as an h=kf receiver), chains it
with the same D, T and sky (Radiance's reference D, blinds30.xml, a year of
Oakland skies from `daylight sky`) and measures the relative RMSE of annual
illuminance against the converged reference (rfluxmtx -ad 262144,
scenes/office/reference/v.mtx, a separate run). Needs Radiance on PATH
(eval "$(../shared/tools/radiance-oracle.sh)") and numpy.

Usage: python3 benches/trace_vs_radiance.py [--matrix view|dc] [--ad 1024 4096 16384 65536]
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
    ap.add_argument("--matrix", choices=["view", "dc"], default="view")
    ap.add_argument("--ref-ad", type=int, default=131072)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    sky = os.path.join(tmp, "sky.smx")
    subprocess.run([DL, "sky", os.path.join(ROOT, "scenes/demo-room/oakland.epw"), "-o", "f",
                    "--output", sky], check=True, stderr=subprocess.DEVNULL)
    S = read(sky)
    if args.matrix == "dc":
        return dc(args, tmp, S)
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

def dc(args, tmp, S):
    grid = os.path.join(tmp, "grid.pts")
    with open(grid, "w") as f:
        for i in range(16):
            for j in range(12):
                f.write(f"{0.25 + 5.5 * i / 15:.4f} {0.3 + 7.4 * j / 11:.4f} 0.8 0 0 1\n")
    n = 192
    skyrec = os.path.join(tmp, "sky.rad")
    open(skyrec, "w").write("#@rfluxmtx h=u u=+Y\nvoid glow ground_glow 0 0 4 1 1 1 0\n"
                            "ground_glow source ground 0 0 4 0 0 -1 180\n"
                            "#@rfluxmtx h=r1 u=+Y\nvoid glow sky_glow 0 0 4 1 1 1 0\n"
                            "sky_glow source sky 0 0 4 0 0 1 180\n")
    oct_ = os.path.join(tmp, "office2.oct")
    with open(oct_, "wb") as f:
        subprocess.run(["oconv", "office.rad", "window_blinds_geometry.rad"], cwd=OFFICE,
                       stdout=f, check=True)
    def radiance(ad, out):
        t0 = time.time()
        with open(grid) as pts, open(out, "wb") as f:
            subprocess.run(["rfluxmtx", "-I+", "-y", str(n), "-ab", "4", "-ad", str(ad), "-lw", "1e-6",
                            "-n", "2", "-faf", "-", skyrec, "-i", oct_], cwd=OFFICE, stdin=pts,
                           stdout=f, check=True, stderr=subprocess.DEVNULL)
        return time.time() - t0
    def annual(DC):
        return sum(179 * w * (DC[..., c] @ S[..., c]) for c, w in enumerate([0.265, 0.670, 0.065]))
    ref_path = os.path.join(tmp, "dc_ref.mtx")
    t = radiance(args.ref_ad, ref_path)
    print(f"reference: rfluxmtx -ab 4 -ad {args.ref_ad}: {t:.1f} s", flush=True)
    ref = annual(read(ref_path))
    def rmse(DC):
        e = annual(DC)
        return np.sqrt(((e - ref) ** 2).sum() / (ref ** 2).sum())
    print("| tool | -ad | seconds | paths/s | relative RMSE of annual illuminance |")
    print("|---|---|---|---|---|")
    for ad in args.ad:
        out = os.path.join(tmp, f"dc_ours_{ad}.mtx")
        t0 = time.time()
        subprocess.run([DL, "matrix", "dc", "--sensors", grid, "--ab", "4", "--ad", str(ad),
                        "--lw", "1e-6", "--backend", "cpu", "-o", out, "office.rad",
                        "window_blinds_geometry.rad"], cwd=OFFICE, check=True, stderr=subprocess.DEVNULL)
        t = time.time() - t0
        print(f"| daylight (CPU) | {ad} | {t:.2f} | {n * ad / t:.3g} | {rmse(read(out)):.4f} |", flush=True)
        out = os.path.join(tmp, f"dc_rad_{ad}.mtx")
        t = radiance(ad, out)
        print(f"| rfluxmtx -n 2 | {ad} | {t:.2f} | {n * ad / t:.3g} | {rmse(read(out)):.4f} |", flush=True)

def subprocess_out(cmd, path):
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    return path

if __name__ == "__main__":
    main()
