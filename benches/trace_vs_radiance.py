#!/usr/bin/env python3
"""Time to reach a given error: our tracer (CPU) against Radiance, side by
side in one run, for the view matrix V of sensors (`--matrix view`, the
default) or of a 128 x 128 fisheye (`--matrix fisheye`), the daylight
coefficients DC (`--matrix dc`) or the sun coefficients Cds (`--matrix cds`).

FISHEYE: V of the occupant's 180-degree fisheye (scenes/office/occupant.vf)
at 128 x 128, ours `daylight matrix view --view` at --ad N paths per pixel
against `vwrays | rfluxmtx -c C` (default -ad), both -ab 3 -lw 1e-4; the
error is the relative RMSE of the pixels' luminance V . T . D . S over every
daylight hour of the year (blinds30 T, Radiance's reference D, Oakland
skies) against rfluxmtx at -c --ref-c (default 32), traced first.

CDS: 192 sensors (the DC grid), the two-phase office with every plastic
black (the glass kept), one sun per Reinhart MF:6 patch centre (5185, a
0.533-degree disk each), ours `daylight matrix sun` against rcontrib with
the suns as glow sources (-dj 0, the five-phase recipe's point of the disk)
at -ab 0 and at -ab 1 -ad 1024; both are deterministic, so the error (the
relative RMSE of a year's direct-sun illuminance Cds . Ssun, gendaymtx -5
.533 -d -m 6) is taken against rcontrib -ab 0 and is a difference of
implementations, not of noise.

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
    ap.add_argument("--matrix", choices=["view", "fisheye", "dc", "cds"], default="view")
    ap.add_argument("--ref-ad", type=int, default=131072)
    ap.add_argument("--c", type=int, nargs="+", default=[1, 2, 4, 8],
                    help="fisheye: rfluxmtx -c rungs (--ad gives ours)")
    ap.add_argument("--ref-c", type=int, default=32)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    if args.matrix == "cds":
        return cds(args, tmp)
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
    if args.matrix == "fisheye":
        return fisheye(args, tmp, S, T, D)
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

def write_grid(tmp):
    """The 192 desk-height sensors of the DC and Cds runs (16 x 12)."""
    grid = os.path.join(tmp, "grid.pts")
    with open(grid, "w") as f:
        for i in range(16):
            for j in range(12):
                f.write(f"{0.25 + 5.5 * i / 15:.4f} {0.3 + 7.4 * j / 11:.4f} 0.8 0 0 1\n")
    return grid, 192

def dc(args, tmp, S):
    grid, n = write_grid(tmp)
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

WINDOW_IN = ("#@rfluxmtx h=kf u=+Z\nvoid glow window_glow 0 0 4 1 1 1 0\n"
             "window_glow polygon window_in 0 0 12  0.5 0 0.9  0.5 0 2.7  5.5 0 2.7  5.5 0 0.9\n")

def fisheye(args, tmp, S, T, D):
    res = ["-x", "128", "-y", "128"]
    vf = os.path.join(OFFICE, "occupant.vf")
    rec = os.path.join(tmp, "window_in.rad")
    open(rec, "w").write(WINDOW_IN)
    oct_ = os.path.join(tmp, "office.oct")
    with open(oct_, "wb") as f:
        subprocess.run(["oconv", "office.rad"], cwd=OFFICE, stdout=f, check=True)
    # Daylight hours only: the luminance of the rest is zero for both.
    day = np.where(S[..., 1].sum(axis=0) > 0)[0]
    TDS = [T[..., c] @ (D[..., c] @ S[:, day, c]) for c in range(3)]
    def lum(V):
        return sum(179 * w * (V[..., c] @ TDS[c]) for c, w in enumerate([0.265, 0.670, 0.065]))
    dims = subprocess.run(["vwrays", "-d"] + res + ["-vf", vf], capture_output=True, text=True,
                          check=True).stdout.split()
    def radiance(c, out):
        t0 = time.time()
        rays = subprocess.Popen(["vwrays", "-ff", "-c", str(c), "-pj", ".7"] + res + ["-vf", vf],
                                stdout=subprocess.PIPE)
        with open(out, "wb") as f:
            subprocess.run(["rfluxmtx", "-ffc", "-c", str(c)] + dims +
                           ["-ab", "3", "-lw", "1e-4", "-n", "2", "-", rec, "-i", oct_],
                           cwd=OFFICE, stdin=rays.stdout, stdout=f, check=True,
                           stderr=subprocess.DEVNULL)
        rays.wait()
        return time.time() - t0
    ref_path = os.path.join(tmp, "v_ref.mtx")
    t = radiance(args.ref_c, ref_path)
    print(f"reference: rfluxmtx -ab 3 -c {args.ref_c}: {t:.1f} s", flush=True)
    ref = lum(read(ref_path))
    def rmse(V):
        e = lum(V)
        return np.sqrt(((e - ref) ** 2).sum() / (ref ** 2).sum())
    px = 128 * 128
    print("| tool | paths per pixel | seconds | paths/s | relative RMSE of hourly pixel luminance |")
    print("|---|---|---|---|---|")
    for ad, c in zip(args.ad, args.c):
        out = os.path.join(tmp, f"v_ours_{ad}.mtx")
        t0 = time.time()
        subprocess.run([DL, "matrix", "view", "--view", vf, "--res", "128x128", "--ab", "3",
                        "--ad", str(ad), "--lw", "1e-4", "--backend", "cpu", "-o", out,
                        "office.rad", "window_blinds_bsdf.rad"], cwd=OFFICE, check=True,
                       stderr=subprocess.DEVNULL)
        t = time.time() - t0
        print(f"| daylight (CPU) | {ad} | {t:.2f} | {px * ad / t:.3g} | {rmse(read(out)):.4f} |",
              flush=True)
        out = os.path.join(tmp, f"v_rad_{c}.mtx")
        t = radiance(c, out)
        print(f"| rfluxmtx -n 2 | -c {c} | {t:.2f} | {px * c / t:.3g} | {rmse(read(out)):.4f} |",
              flush=True)

def cds(args, tmp):
    grid, n = write_grid(tmp)
    epw = os.path.join(ROOT, "scenes/demo-room/oakland.epw")
    ssun_path = os.path.join(tmp, "ssun.smx")
    with open(ssun_path, "wb") as f:
        subprocess.run(["gendaymtx", "-5", ".533", "-d", "-m", "6", "-of", epw], stdout=f,
                       check=True, stderr=subprocess.DEVNULL)
    Ssun = read(ssun_path)
    # Every plastic black, the glass as it is, and the suns.
    black = os.path.join(tmp, "black.mat")
    with open(os.path.join(OFFICE, "materials.mat")) as src, open(black, "w") as dst:
        lines = [l for l in src.read().split("\n") if not l.startswith("#")]
        words = " ".join(lines).split()
        i = 0
        while i < len(words):
            mod, typ, name = words[i:i + 3]
            i += 3
            ns = int(words[i]); strs = words[i + 1:i + 1 + ns]; i += 1 + ns
            ni = int(words[i]); i += 1 + ni
            nr = int(words[i]); reals = words[i + 1:i + 1 + nr]; i += 1 + nr
            if typ == "plastic":
                reals = ["0"] * 5
            dst.write(f"{mod} {typ} {name} {ns} {' '.join(strs)} 0 {nr} {' '.join(reals)}\n")
    suns = os.path.join(tmp, "suns.rad")
    cnt = subprocess.run(["cnt", "5185"], capture_output=True, check=True).stdout
    with open(suns, "wb") as f:
        f.write(b"void light solar 0 0 3 1e6 1e6 1e6\n")
        f.write(subprocess.run(["rcalc", "-e", "MF:6", "-f", "reinhart.cal", "-e", "Rbin=recno",
                                "-o", "solar source sun 0 0 4 ${Dx} ${Dy} ${Dz} 0.533"],
                               input=cnt, capture_output=True, check=True).stdout)
    oct_ = os.path.join(tmp, "black.oct")
    with open(oct_, "wb") as f:
        subprocess.run(["oconv", black, "room.rad", "desks.rad", "exterior.rad",
                        "window_blinds_geometry.rad", suns], cwd=OFFICE, stdout=f, check=True)
    def annual(C):
        return sum(179 * w * (C[..., c] @ Ssun[..., c]) for c, w in enumerate([0.265, 0.670, 0.065]))
    def radiance(ab, out):
        t0 = time.time()
        amb = ["-ab", "0"] if ab == 0 else ["-ab", "1", "-ad", "1024", "-lw", "1e-5"]
        with open(grid) as pts, open(out, "wb") as f:
            subprocess.run(["rcontrib", "-I+", "-h", "-faf", "-n", "2", "-y", str(n)] + amb +
                           ["-dc", "1", "-dt", "0", "-dj", "0", "-e", "MF:6", "-f", "reinhartb.cal",
                            "-b", "rbin", "-bn", "Nrbins", "-m", "solar", oct_],
                           cwd=OFFICE, stdin=pts, stdout=f, check=True, stderr=subprocess.DEVNULL)
        # rcontrib -h writes no header: give the array its shape.
        a = np.fromfile(out, dtype="<f4").astype(float)
        return time.time() - t0, a.reshape(n, -1, 3)
    t_ref, ref_m = radiance(0, os.path.join(tmp, "cds_rad0.flt"))
    ref = annual(ref_m)
    def rmse(C):
        e = annual(C)
        return np.sqrt(((e - ref) ** 2).sum() / (ref ** 2).sum())
    print("| tool | settings | seconds | shadow rays/s | relative RMSE of annual direct-sun illuminance (vs rcontrib -ab 0) |")
    print("|---|---|---|---|---|")
    pairs = n * 5185
    print(f"| rcontrib -n 2 | -ab 0 -dj 0 | {t_ref:.2f} | {pairs / t_ref:.3g} | 0 (the reference) |", flush=True)
    out = os.path.join(tmp, "cds_ours.mtx")
    t0 = time.time()
    subprocess.run([DL, "matrix", "sun", "--sensors", grid, "-m", "6", "--backend", "cpu", "-o", out,
                    "office.rad", "window_blinds_geometry.rad"], cwd=OFFICE, check=True,
                   stderr=subprocess.DEVNULL)
    t = time.time() - t0
    print(f"| daylight (CPU) | point sun, exact shadow rays | {t:.2f} | {pairs / t:.3g} | {rmse(read(out)):.4f} |",
          flush=True)
    t, m = radiance(1, os.path.join(tmp, "cds_rad1.flt"))
    print(f"| rcontrib -n 2 | -ab 1 -ad 1024 -dj 0 | {t:.2f} | {pairs / t:.3g} | {rmse(m):.4f} |", flush=True)

def subprocess_out(cmd, path):
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    return path

if __name__ == "__main__":
    main()
