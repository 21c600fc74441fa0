//! First hits against Radiance's rtrace: 100,000 random rays per scene
//! (fixtures/rtrace, made by make_rtrace.sh with the real rtrace). A ray
//! agrees when both miss, or both hit the same surface (by name) at
//! distances within 1e-4 relative. A disagreement counts as an edge grazer
//! when the hit point lies within 1e-4 of the distance (plus 1e-6) of an
//! edge of a triangle of either surface, or both distances agree (a tie
//! between surfaces that meet at the hit point); anything else fails.
//! Traversal is f32; the distance of the chosen triangle is recomputed in
//! f64 from the f64 ray (`Accel::refine_t`), as rtrace works in double.

use daylight_accel::{mesh_scene, Accel, Mesh, Quality, Ray, Tessellation};
use daylight_scene::{parse_files, ParseOptions, Scene};
use std::path::{Path, PathBuf};

fn splitmix(mut x: u64) -> f64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 31;
    (x >> 11) as f64 / (1u64 << 53) as f64
}

/// The rays of gen_rays.py, in f64.
fn ray(seed: u64, i: u64, lo: [f64; 3], hi: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let base = seed.wrapping_mul(0x0100_0000_01B3);
    let u: Vec<f64> = (0..5)
        .map(|k| splitmix(base.wrapping_add(8 * i + k)))
        .collect();
    let o = [0, 1, 2].map(|k| lo[k] + u[k] * (hi[k] - lo[k]));
    let z = 2.0 * u[3] - 1.0;
    let phi = 2.0 * std::f64::consts::PI * u[4];
    let s = (1.0 - z * z).max(0.0).sqrt();
    (o, [s * phi.cos(), s * phi.sin(), z])
}

fn seg_dist(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    let l2 = ab.iter().map(|c| c * c).sum::<f64>();
    let t = if l2 > 0.0 {
        (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (0..3)
        .map(|k| (ap[k] - t * ab[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Distance from p to the nearest triangle edge of primitive `prim`.
fn edge_distance(mesh: &Mesh, by_prim: &[Vec<usize>], prim: usize, p: [f64; 3]) -> f64 {
    let mut d = f64::INFINITY;
    for &t in &by_prim[prim] {
        let v = mesh.triangles[t].v;
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            d = d.min(seg_dist(p, v[a], v[b]));
        }
    }
    d
}

#[derive(Debug, Default)]
struct Stats {
    rays: usize,
    hits: usize,
    agree: usize,
    /// Different surface at the same distance (coincident or meeting
    /// surfaces: which one is "first" is a tie).
    ties: usize,
    /// Near an edge of either surface.
    grazers: usize,
    failures: usize,
    max_rel: f64,
}

fn run_case(line: &str, root: &Path, dir: &Path) -> Stats {
    let (params, files) = line.split_once(':').unwrap();
    let p: Vec<&str> = params.split_whitespace().collect();
    let name = p[0];
    let n: usize = p[1].parse().unwrap();
    let seed: u64 = p[2].parse().unwrap();
    let f: Vec<f64> = p[3..9].iter().map(|v| v.parse().unwrap()).collect();
    let (lo, hi) = ([f[0], f[1], f[2]], [f[3], f[4], f[5]]);
    let files: Vec<PathBuf> = files.split_whitespace().map(|f| root.join(f)).collect();
    let scene: Scene = parse_files(&files, &ParseOptions::default()).unwrap();
    let tess = Tessellation {
        relative_sagitta: 2e-5,
        min_segments: 8,
        max_segments: 4096,
    };
    let mesh = mesh_scene(&scene, &tess);
    let accel = Accel::build(&mesh, Quality::Medium);
    let mut by_prim = vec![Vec::new(); scene.primitives.len()];
    for (i, t) in mesh.triangles.iter().enumerate() {
        by_prim[t.primitive as usize].push(i);
    }
    let golden = daylight_testkit::read_text(dir.join(format!("{name}.txt")));
    let mut st = Stats::default();
    let mut shown = 0;
    for (i, g) in golden.lines().enumerate() {
        let (l, surf) = g.split_once(' ').unwrap();
        let l: f64 = l.parse().unwrap();
        let (o, d) = ray(seed, i as u64, lo, hi);
        let r = Ray::new(o.map(|c| c as f32), d.map(|c| c as f32), 0.0);
        let ours = accel.closest_hit(&r);
        st.rays += 1;
        let radiance_hit = surf != "*";
        st.hits += usize::from(radiance_hit);
        let ours_name = ours.map(|h| {
            let prim = mesh.triangles[h.triangle as usize].primitive as usize;
            (
                scene.primitives[prim].name.as_str(),
                prim,
                accel.refine_t(&h, o, d),
            )
        });
        let ok = match (radiance_hit, ours_name) {
            (false, None) => true,
            (true, Some((nm, _, t))) if nm == surf => {
                let rel = (t - l).abs() / l.max(1e-9);
                st.max_rel = st.max_rel.max(rel);
                rel <= 1e-4
            }
            _ => false,
        };
        if ok {
            st.agree += 1;
            continue;
        }
        // A disagreement: is it an edge grazer?
        let tol = |t: f64| 1e-4 * t + 1e-6;
        let mut grazer = false;
        if let Some((_, prim, t)) = ours_name {
            if radiance_hit && (t - l).abs() <= tol(l) {
                st.ties += 1;
                continue;
            }
            let p = [0, 1, 2].map(|k| o[k] + t * d[k]);
            grazer |= edge_distance(&mesh, &by_prim, prim, p) <= tol(t);
        }
        if radiance_hit {
            let p = [0, 1, 2].map(|k| o[k] + l * d[k]);
            if let Some(prim) = scene.primitives.iter().rposition(|q| q.name == surf) {
                grazer |= edge_distance(&mesh, &by_prim, prim, p) <= tol(l);
            }
        }
        if grazer {
            st.grazers += 1;
        } else {
            st.failures += 1;
            if shown < 5 {
                shown += 1;
                eprintln!("{name}: ray {i} {o:?} {d:?}: rtrace {l} {surf}, ours {ours_name:?}");
            }
        }
    }
    assert_eq!(st.rays, n, "{name}: fixture length");
    eprintln!("{name}: {st:?}");
    st
}

#[test]
#[ignore = "slow: accuracy against Radiance; .ci/run runs it"]
fn first_hits_match_rtrace() {
    let root = daylight_testkit::root();
    let dir = daylight_testkit::fixture(daylight_testkit::Fixtures::Accel, "rtrace");
    let cases = std::fs::read_to_string(dir.join("cases.txt")).unwrap();
    let mut total = Stats::default();
    for line in cases
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let s = run_case(line, &root, &dir);
        assert_eq!(s.rays, 100_000);
        assert_eq!(s.failures, 0, "{line}");
        // Edge grazers are rare (under 0.1% of the rays), and so are ties
        // (under 0.5%: the rfluxmtx scene has coincident walls).
        assert!(s.grazers * 1000 <= s.rays, "{line}: {s:?}");
        assert!(s.ties * 200 <= s.rays, "{line}: {s:?}");
        total.rays += s.rays;
        total.hits += s.hits;
        total.grazers += s.grazers;
    }
    assert!(total.hits > 300_000);
}
