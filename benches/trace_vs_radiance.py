#!/usr/bin/env python3
"""Time to reach a given error: our tracer (CPU) against Radiance, side by
side in one run, for the view matrix V of sensors (`--matrix view`, the
default) or of a 128 x 128 fisheye (`--matrix fisheye`), the daylight
coefficients DC (`--matrix dc`) or the sun coefficients Cds (`--matrix cds`).

FISHEYE: V of the occupant's 180-degree fisheye (scenes/office/occupant.vf)
at 128 x 128, ours `daylight matrix view --view` at --ad N paths per pixel
against `vwrays -pj 0 | rfluxmtx -c C` (default -ad; both through each
pixel's centre), both -ab 3 -lw 1e-4; the
error is the relative RMSE of the pixels' luminance V . T . D . S over every
daylight hour of the year (blinds30 T, Radiance's reference D, Oakland
skies) against rfluxmtx at -c --ref-c (default 32), traced first.

CDS: 192 sensors (the DC grid), the two-phase office with every plastic
black (the glass kept; the slats block), one sun per Reinhart MF:6 patch
centre (5185, a 0.533-degree disk each), ours `daylight matrix sun --disk
N` against rcontrib -ab 0 with the suns as light sources: at N = 1 the
disk's centre (-dj 0, the five-phase recipe), else N jittered shadow rays
per sun (-dj 1 -c N). The error is the relative RMSE of a year's
direct-sun illuminance Cds . Ssun (gendaymtx -5 .533 -d -m 6) against
rcontrib -dj 1 -c --ref-c (default 1024), traced first: where a slat edge
cuts a sun's disk only the disk's samples see how much of it shows.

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
(docs/radiance.md) and numpy.

Usage: python3 benches/trace_vs_radiance.py [--matrix view|dc] [--ad 1024 4096 16384 65536]
"""
import argparse, os, shutil, subprocess, sys, tempfile, time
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

# 179 lm/W times Radiance's RGB luminance weights.
RGB_LUX = [179 * 0.265, 179 * 0.670, 179 * 0.065]

def lux_of(A, B):
    """The photometric value of the RGB product A . B (A rows x B columns)."""
    return sum(w * (A[..., c] @ B[..., c]) for c, w in enumerate(RGB_LUX))

def rel_rmse(e, ref):
    """Relative RMSE of e against ref."""
    return np.sqrt(((e - ref) ** 2).sum() / (ref ** 2).sum())

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ad", type=int, nargs="+", default=[1024, 4096, 16384, 65536])
    ap.add_argument("--matrix", choices=["view", "fisheye", "dc", "cds"], default="view")
    ap.add_argument("--ref-ad", type=int, default=131072)
    ap.add_argument("--c", type=int, nargs="+", default=[1, 2, 4, 8],
                    help="fisheye: rfluxmtx -c rungs (--ad gives ours); cds: rays per sun")
    ap.add_argument("--ref-c", type=int, default=32,
                    help="fisheye: the reference's rfluxmtx -c; cds: its rays per sun")
    args = ap.parse_args()
    missing = [t for t in ("oconv", "rfluxmtx", "rcontrib", "vwrays", "rcalc", "gendaymtx")
               if shutil.which(t) is None]
    if missing:
        sys.exit(f"{sys.argv[0]}: {' '.join(missing)} not on PATH: "
                 "put Radiance on PATH first (docs/radiance.md)")
    tmp = tempfile.mkdtemp()
    if args.matrix == "cds":
        return cds(args, tmp)
    sky = os.path.join(tmp, "sky.smx")
    subprocess.run([DL, "sky", os.path.join(ROOT, "scenes/weather/oakland.epw"), "-o", "f",
                    "--output", sky], check=True, stderr=subprocess.DEVNULL)
    S = read(sky)
    if args.matrix == "dc":
        return dc(args, tmp, S)
    T = read(subprocess_out([DL, "bsdf", "klems", os.path.join(OFFICE, "blinds30.xml"),
                             "-o", os.path.join(tmp, "t.mtx")], os.path.join(tmp, "t.mtx")))
    D = read(os.path.join(OFFICE, "reference/d.mtx"))
    if args.matrix == "fisheye":
        return fisheye(args, tmp, S, T, D)
    TDS = np.stack([T[..., c] @ (D[..., c] @ S[..., c]) for c in range(3)], axis=-1)
    ref = lux_of(read(os.path.join(OFFICE, "reference/v.mtx")), TDS)
    def rmse(V):
        return rel_rmse(lux_of(V, TDS), ref)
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

def desk_grid():
    """The 192 desk-height sensors of the DC and Cds runs (16 x 12), the
    tests' own (scenes/office/reference/make_dc.sh writes them)."""
    return os.path.join(OFFICE, "reference/grid192.pts"), 192

def dc(args, tmp, S):
    grid, n = desk_grid()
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
    ref_path = os.path.join(tmp, "dc_ref.mtx")
    t = radiance(args.ref_ad, ref_path)
    print(f"reference: rfluxmtx -ab 4 -ad {args.ref_ad}: {t:.1f} s", flush=True)
    ref = lux_of(read(ref_path), S)
    def rmse(DC):
        return rel_rmse(lux_of(DC, S), ref)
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
    TDS = np.stack([T[..., c] @ (D[..., c] @ S[:, day, c]) for c in range(3)], axis=-1)
    dims = subprocess.run(["vwrays", "-d"] + res + ["-vf", vf], capture_output=True, text=True,
                          check=True).stdout.split()
    def radiance(c, out):
        t0 = time.time()
        # -pj 0: every ray through the pixel's centre, as ours traces a
        # pixel (rfluxmtx's usual -pj .7 averages 70% of the pixel's area
        # instead: a different quantity at edges, 6.6% RMSE here).
        rays = subprocess.Popen(["vwrays", "-ff", "-c", str(c), "-pj", "0"] + res + ["-vf", vf],
                                stdout=subprocess.PIPE)
        with open(out, "wb") as f:
            subprocess.run(["rfluxmtx", "-fff", "-c", str(c)] + dims +
                           ["-ab", "3", "-lw", "1e-4", "-n", "2", "-", rec, "-i", oct_],
                           cwd=OFFICE, stdin=rays.stdout, stdout=f, check=True,
                           stderr=subprocess.DEVNULL)
        rays.wait()
        return time.time() - t0
    ref_path = os.path.join(tmp, "v_ref.mtx")
    t = radiance(args.ref_c, ref_path)
    print(f"reference: rfluxmtx -ab 3 -c {args.ref_c}: {t:.1f} s", flush=True)
    ref = lux_of(read(ref_path), TDS)
    def rmse(V):
        return rel_rmse(lux_of(V, TDS), ref)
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
    grid, n = desk_grid()
    epw = os.path.join(ROOT, "scenes/weather/oakland.epw")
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
    # One sun per MF:6 patch centre, in reinhartb.cal's order (its rbin of
    # each direction is checked to be the sun's index).
    dirs = []
    rowmax = 7 * 6 + 1
    rah = (np.pi / 2) / (rowmax - 0.5)
    for row in range(rowmax):
        naz = 1 if row == rowmax - 1 else 6 * [30, 30, 24, 24, 18, 12, 6][row // 6]
        alt = np.pi / 2 if row == rowmax - 1 else (row + 0.5) * rah
        for col in range(naz):
            az = 2 * np.pi * col / naz
            dirs.append((np.sin(az) * np.cos(alt), np.cos(az) * np.cos(alt), np.sin(alt)))
    text = "".join(f"{x:.9f} {y:.9f} {z:.9f}\n" for x, y, z in dirs)
    bins = subprocess.run(["rcalc", "-f", "reinhartb.cal", "-e", "MF:6", "-e", "Dx=$1;Dy=$2;Dz=$3",
                           "-o", "${rbin}"], input=text.encode(), capture_output=True,
                          check=True).stdout.split()
    assert [int(b) for b in bins] == list(range(len(dirs))), "sun order differs from rbin"
    suns = os.path.join(tmp, "suns.rad")
    with open(suns, "w") as f:
        f.write("void light solar 0 0 3 1e6 1e6 1e6\n")
        for k, (x, y, z) in enumerate(dirs):
            f.write(f"solar source sun{k} 0 0 4 {x:.9f} {y:.9f} {z:.9f} 0.533\n")
    oct_ = os.path.join(tmp, "black.oct")
    with open(oct_, "wb") as f:
        subprocess.run(["oconv", black, "room.rad", "desks.rad", "exterior.rad",
                        "window_blinds_geometry.rad", suns], cwd=OFFICE, stdout=f, check=True)
    def radiance(c, out):
        """rcontrib -ab 0: c = 0 the centre of each disk (-dj 0), else c
        jittered shadow rays per sun (-dj 1 -c c)."""
        samp = ["-dj", "0"] if c == 0 else ["-dj", "1", "-c", str(c)]
        # rcontrib -c sums c input rays into each record: every sensor c
        # times in a row.
        src = grid
        if c > 1:
            src = os.path.join(tmp, f"grid_x{c}.pts")
            with open(grid) as g, open(src, "w") as f:
                f.write("".join(line * c for line in g))
        t0 = time.time()
        with open(src) as pts, open(out, "wb") as f:
            subprocess.run(["rcontrib", "-I+", "-h", "-faf", "-n", "2", "-y", str(n), "-ab", "0",
                            "-dc", "1", "-dt", "0"] + samp +
                           ["-f", "reinhartb.cal", "-e", "MF:6",
                            "-b", "rbin", "-bn", "Nrbins", "-m", "solar", oct_],
                           cwd=OFFICE, stdin=pts, stdout=f, check=True, stderr=subprocess.DEVNULL)
        # rcontrib -h writes no header: give the array its shape, and the
        # ground column (reinhartb.cal bins the sky only) that the sky
        # matrix and ours have first.
        a = np.fromfile(out, dtype="<f4").astype(float).reshape(n, -1, 3)
        return time.time() - t0, np.concatenate([np.zeros((n, 1, 3)), a], axis=1)
    t_ref, ref_m = radiance(args.ref_c, os.path.join(tmp, "cds_ref.flt"))
    print(f"reference: rcontrib -ab 0 -dj 1 -c {args.ref_c}: {t_ref:.1f} s", flush=True)
    ref = lux_of(ref_m, Ssun)
    def rmse(C):
        return rel_rmse(lux_of(C, Ssun), ref)
    print("| tool | shadow rays per sun | seconds | shadow rays/s | relative RMSE of annual direct-sun illuminance |")
    print("|---|---|---|---|---|")
    pairs = n * 5185
    for k, c in enumerate(args.c):
        out = os.path.join(tmp, f"cds_ours_{c}.mtx")
        t0 = time.time()
        subprocess.run([DL, "matrix", "sun", "--sensors", grid, "-m", "6", "--disk", str(c),
                        "--backend", "cpu", "-o", out, "office.rad", "window_blinds_geometry.rad"],
                       cwd=OFFICE, check=True, stderr=subprocess.DEVNULL)
        t = time.time() - t0
        print(f"| daylight (CPU) | {c} | {t:.2f} | {pairs * c / t:.3g} | {rmse(read(out)):.4f} |",
              flush=True)
        t, m = radiance(0 if c == 1 else c, os.path.join(tmp, f"cds_rad_{c}.flt"))
        what = "1 (-dj 0)" if c == 1 else f"{c} (-dj 1 -c {c})"
        print(f"| rcontrib -n 2 | {what} | {t:.2f} | {pairs * c / t:.3g} | {rmse(m):.4f} |", flush=True)

def subprocess_out(cmd, path):
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    return path

if __name__ == "__main__":
    main()
