//! Radiance's `genprism`, run natively: a polygon in the XY plane extruded
//! along a vector, optionally with rounded vertical edges (`-r`), without
//! end caps (`-e`) or with the polygon taken as already closed (`-c`).
//! Names, vertex order and output order follow genprism.c.

use crate::Primitive;

/// genprism.c's FTINY, kept absolute on purpose: the output must be
/// genprism's, and genprism rejects sides, extrusions and corner radii
/// shorter than 1e-6 units (and overlapping sides, where `1 + cos` is
/// within it: a ratio) whatever the unit. No model in any practical unit
/// (metres to millimetres) has a real side that short.
const FTINY: f64 = 1e-6;

struct Prism<'a> {
    mat: &'a str,
    name: &'a str,
    v: Vec<[f64; 2]>,
    l: [f64; 3],
    llen: f64,
    crad: f64,
    u: Vec<[f64; 2]>,
    a: Vec<f64>,
    out: Vec<Primitive>,
    proto: &'a Primitive,
}

impl Prism<'_> {
    fn push(&mut self, kind: &str, suffix: String, reals: Vec<f64>) {
        let mut p = self.proto.clone();
        p.modifier = self.mat.to_string();
        p.kind = kind.into();
        p.name = format!("{}.{suffix}", self.name);
        p.reals = reals;
        self.out.push(p);
    }

    fn rounding(&mut self) -> Result<(), String> {
        let n = self.v.len();
        self.u = vec![[0.0; 2]; n];
        self.a = vec![0.0; n];
        let mut v0 = self.v[n - 1];
        for i in 0..n {
            let v1 = self.v[i];
            let d = [v0[0] - v1[0], v0[1] - v1[1]];
            let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if l <= FTINY {
                return Err("degenerate side in prism".into());
            }
            self.u[i] = [d[0] / l, d[1] / l];
            v0 = v1;
        }
        let mut w1 = self.u[0];
        for i in (0..n).rev() {
            let w0 = self.u[i];
            let l = w0[0] * w1[0] + w0[1] * w1[1];
            if 1.0 + l <= FTINY {
                return Err("overlapping sides in prism".into());
            }
            self.a[i] = if 1.0 - l <= 0.0 {
                0.0
            } else {
                let a = ((1.0 - l) / (1.0 + l)).sqrt();
                if (w1[0] * w0[1] - w1[1] * w0[0] > 0.0) != (self.l[2] > 0.0) {
                    -a
                } else {
                    a
                }
            };
            w1 = w0;
        }
        Ok(())
    }

    fn corner(&self, i: usize, lift: bool) -> [f64; 2] {
        let (v, u, a, r) = (self.v[i], self.u[i], self.a[i], self.crad);
        let (ox, oy) = if lift {
            (self.l[0], self.l[1])
        } else {
            (0.0, 0.0)
        };
        [
            v[0] + ox + r * (a * u[0] - u[1]),
            v[1] + oy + r * (a * u[1] + u[0]),
        ]
    }

    fn ends(&mut self) {
        let l = self.l;
        let b: Vec<f64> = self.v.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
        self.push("polygon", "b".into(), b);
        let t: Vec<f64> = self
            .v
            .iter()
            .rev()
            .flat_map(|p| [p[0] + l[0], p[1] + l[1], l[2]])
            .collect();
        self.push("polygon", "t".into(), t);
    }

    fn rends(&mut self) {
        let n = self.v.len();
        let r = self.crad;
        let z = self.l[2];
        let bottom: Vec<f64> = (0..n)
            .flat_map(|i| {
                let c = self.corner(i, false);
                [c[0], c[1], 0.0]
            })
            .collect();
        self.push("polygon", "b".into(), bottom);
        let top: Vec<f64> = (0..n)
            .rev()
            .flat_map(|i| {
                let c = self.corner(i, true);
                [c[0], c[1], z]
            })
            .collect();
        self.push("polygon", "t".into(), top);
        for lift in [false, true] {
            let cz = if lift { z - r } else { r };
            let tag = if lift { 't' } else { 'b' };
            let cl = self.corner(n - 1, lift);
            let mut c0 = [cl[0], cl[1], cz];
            for i in 0..n {
                let c1 = if i < n - 1 {
                    let c = self.corner(i, lift);
                    [c[0], c[1], cz]
                } else {
                    [cl[0], cl[1], cz]
                };
                if self.a[i] > 0.0 {
                    self.push(
                        "sphere",
                        format!("{tag}c{}", i + 1),
                        vec![c1[0], c1[1], c1[2], r],
                    );
                }
                self.push(
                    "cylinder",
                    format!("{tag}e{}", i + 1),
                    vec![c0[0], c0[1], c0[2], c1[0], c1[1], c1[2], r],
                );
                c0 = c1;
            }
        }
    }

    fn side(&mut self, n0: usize, n1: usize) {
        let (v, l) = (&self.v, self.l);
        let r = vec![
            v[n0][0],
            v[n0][1],
            0.0,
            v[n0][0] + l[0],
            v[n0][1] + l[1],
            l[2],
            v[n1][0] + l[0],
            v[n1][1] + l[1],
            l[2],
            v[n1][0],
            v[n1][1],
            0.0,
        ];
        self.push("polygon", format!("{}", n0 + 1), r);
    }

    fn rside(&mut self, n0: usize, n1: usize) {
        let (l, r, u1) = (self.l, self.crad, self.u[n1]);
        let s = (l[1] * u1[0] - l[0] * u1[1]) / self.llen;
        let t = if !(-FTINY..=FTINY).contains(&s) {
            let c = (1.0 - s * s).sqrt();
            [(c - 1.0) * u1[1], (1.0 - c) * u1[0], s]
        } else {
            [0.0; 3]
        };
        let (v0, v1, a0, a1) = (self.v[n0], self.v[n1], self.a[n0], self.a[n1]);
        let reals = vec![
            v0[0] + r * (t[0] - a0 * u1[0]),
            v0[1] + r * (t[1] - a0 * u1[1]),
            r * (t[2] + 1.0),
            v0[0] + l[0] + r * (t[0] - a0 * u1[0]),
            v0[1] + l[1] + r * (t[1] - a0 * u1[1]),
            l[2] + r * (t[2] - 1.0),
            v1[0] + l[0] + r * (t[0] + a1 * u1[0]),
            v1[1] + l[1] + r * (t[1] + a1 * u1[1]),
            l[2] + r * (t[2] - 1.0),
            v1[0] + r * (t[0] + a1 * u1[0]),
            v1[1] + r * (t[1] + a1 * u1[1]),
            r * (t[2] + 1.0),
        ];
        self.push("polygon", format!("{}", n0 + 1), reals);
        if a1 < 0.0 {
            return;
        }
        let c = self.corner(n1, false);
        let ct = self.corner(n1, true);
        self.push(
            "cylinder",
            format!("e{}", n0 + 1),
            vec![c[0], c[1], r, ct[0], ct[1], l[2] - r, r],
        );
    }
}

/// Runs `genprism` with `args` (without the program name). `read` returns
/// the text of a vertex file named on the command line (resolved by the
/// caller relative to the including file).
pub(crate) fn genprism(
    args: &[String],
    proto: &Primitive,
    read: &mut dyn FnMut(&str) -> Result<String, String>,
) -> Result<Vec<Primitive>, String> {
    const USAGE: &str =
        "usage: genprism material name { vfile | N v1 v2 .. vN } [-l lvect][-r radius][-c][-e]";
    if args.len() < 3 {
        return Err(USAGE.into());
    }
    let num = |s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("not a number: \"{s}\""))
    };
    let mut v: Vec<[f64; 2]> = Vec::new();
    let mut an;
    if args[2] == "-" {
        return Err("vertices from standard input are not read".into());
    } else if args[2].starts_with(|c: char| c.is_ascii_digit()) {
        let n: usize = args[2].parse().map_err(|_| USAGE.to_string())?;
        if args.len() < 3 + 2 * n {
            return Err(USAGE.into());
        }
        for k in 0..n {
            v.push([num(&args[3 + 2 * k])?, num(&args[4 + 2 * k])?]);
        }
        an = 3 + 2 * n;
    } else {
        let text = read(&args[2])?;
        let vals: Vec<f64> = text
            .split_whitespace()
            .map_while(|w| w.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect();
        for c in vals.chunks_exact(2) {
            v.push([c[0], c[1]]);
        }
        an = 3;
    }
    if v.len() < 3 {
        return Err("not enough vertices".into());
    }
    let mut l = [0.0, 0.0, 1.0];
    let mut crad = 0.0;
    let mut ends = true;
    let mut complete = false;
    while an < args.len() {
        match args[an].as_str() {
            "-l" => {
                if an + 3 >= args.len() {
                    return Err(USAGE.into());
                }
                l = [
                    num(&args[an + 1])?,
                    num(&args[an + 2])?,
                    num(&args[an + 3])?,
                ];
                an += 3;
            }
            "-r" => {
                an += 1;
                crad = num(args.get(an).ok_or(USAGE)?)?;
            }
            "-e" => ends = !ends,
            "-c" => complete = !complete,
            _ => return Err(USAGE.into()),
        }
        an += 1;
    }
    let llen = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
    if llen <= FTINY {
        return Err("zero extrusion vector".into());
    }
    let mut p = Prism {
        mat: &args[0],
        name: &args[1],
        v,
        l,
        llen,
        crad,
        u: Vec::new(),
        a: Vec::new(),
        out: Vec::new(),
        proto,
    };
    let round = crad > FTINY;
    if round {
        if crad > l[2].abs() {
            return Err("rounding greater than height".into());
        }
        p.rounding()?;
    }
    if ends {
        if round {
            p.rends();
        } else {
            p.ends();
        }
    }
    let n = p.v.len();
    for i in 0..n - 1 {
        if round {
            p.rside(i, i + 1);
        } else {
            p.side(i, i + 1);
        }
    }
    if !complete {
        if round {
            p.rside(n - 1, 0);
        } else {
            p.side(n - 1, 0);
        }
    }
    Ok(p.out)
}
