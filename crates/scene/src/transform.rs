//! Radiance's `xform`: transform arguments, their 4x4 matrix, and how each
//! primitive type's arguments change under it.
//!
//! Conventions as Radiance's `xf.c`: points are row vectors, `p' = p M`, and
//! transforms compose left to right in the order given (`-rx 90 -t 1 0 0`
//! rotates first, then translates). `-i n` repeats the transforms that
//! follow it (up to the next `-i`) n times; `-a n` makes n copies, copy k
//! carrying `-i k` and the name prefix `a<k>` (or `<prefix>.<k>` after -n),
//! which is how Radiance's `doarray` expands it. Rotations are in degrees.

use crate::types::type_info;
use crate::Primitive;

/// A similarity transform: a 4x4 matrix (row-vector convention) and its
/// scale factor (negative when the transform mirrors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// The matrix; a point maps to `[x y z 1] m`.
    pub m: [[f64; 4]; 4],
    /// The uniform scale factor; negative if the transform mirrors.
    pub scale: f64,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

fn mul(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut r = [[0.0; 4]; 4];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

const IDENT: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        m: IDENT,
        scale: 1.0,
    };

    /// This transform followed by `next`.
    pub fn then(&self, next: &Transform) -> Transform {
        Transform {
            m: mul(&self.m, &next.m),
            scale: self.scale * next.scale,
        }
    }

    /// Transforms a point.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        [
            p[0] * m[0][0] + p[1] * m[1][0] + p[2] * m[2][0] + m[3][0],
            p[0] * m[0][1] + p[1] * m[1][1] + p[2] * m[2][1] + m[3][1],
            p[0] * m[0][2] + p[1] * m[1][2] + p[2] * m[2][2] + m[3][2],
        ]
    }

    /// Transforms a direction (no translation).
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        [
            v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0],
            v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1],
            v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2],
        ]
    }

    /// Parses transform options from the start of `args`, as Radiance's
    /// `xf()`: returns the transform and how many words it used. It stops at
    /// the first word that is not a transform option (or a malformed one).
    pub fn parse(args: &[String]) -> (Transform, usize) {
        let mut ret = Transform::IDENTITY;
        let mut xfmat = IDENT;
        let mut xfsca = 1.0;
        let mut icnt: i64 = 1;
        let num = |i: usize| -> Option<f64> { args.get(i).and_then(|s| parse_num(s)) };
        let mut i = 0;
        while i < args.len() && args[i].starts_with('-') {
            let a = args[i].as_str();
            let mut m4 = IDENT;
            match a {
                "-t" => match (num(i + 1), num(i + 2), num(i + 3)) {
                    (Some(x), Some(y), Some(z)) => {
                        m4[3] = [x, y, z, 1.0];
                        i += 3;
                    }
                    _ => break,
                },
                "-rx" | "-ry" | "-rz" => {
                    let Some(deg) = num(i + 1) else { break };
                    let r = deg.to_radians();
                    let (s, c) = r.sin_cos();
                    match a {
                        "-rx" => {
                            m4[1][1] = c;
                            m4[2][2] = c;
                            m4[1][2] = s;
                            m4[2][1] = -s;
                        }
                        "-ry" => {
                            m4[0][0] = c;
                            m4[2][2] = c;
                            m4[2][0] = s;
                            m4[0][2] = -s;
                        }
                        _ => {
                            m4[0][0] = c;
                            m4[1][1] = c;
                            m4[0][1] = s;
                            m4[1][0] = -s;
                        }
                    }
                    i += 1;
                }
                "-s" => {
                    let Some(s) = num(i + 1) else { break };
                    if s == 0.0 {
                        break;
                    }
                    xfsca *= s;
                    m4[0][0] = s;
                    m4[1][1] = s;
                    m4[2][2] = s;
                    i += 1;
                }
                "-mx" | "-my" | "-mz" => {
                    let k = (a.as_bytes()[2] - b'x') as usize;
                    m4[k][k] = -1.0;
                    xfsca *= -1.0;
                }
                "-i" => {
                    // Counts beyond MAX_REPEAT are taken as malformed (a
                    // typo or hostile input would otherwise loop for ages).
                    let Some(n) = args
                        .get(i + 1)
                        .and_then(|s| s.parse::<i64>().ok())
                        .filter(|n| (0..=MAX_REPEAT).contains(n))
                    else {
                        break;
                    };
                    repeat(&mut ret, &xfmat, xfsca, icnt);
                    icnt = n;
                    xfmat = IDENT;
                    xfsca = 1.0;
                    i += 2;
                    continue;
                }
                _ => break,
            }
            xfmat = mul(&xfmat, &m4);
            i += 1;
        }
        repeat(&mut ret, &xfmat, xfsca, icnt);
        (ret, i)
    }
}

/// Appends `xfmat` (scale `xfsca`) `n` times to `ret`: one by one, as
/// Radiance does, for counts up to 64 (so results match it bit for bit), and
/// by repeated squaring beyond (so that `-a` copies times `-i` counts stay
/// cheap).
fn repeat(ret: &mut Transform, xfmat: &[[f64; 4]; 4], xfsca: f64, n: i64) {
    if n <= 64 {
        for _ in 0..n.max(0) {
            ret.m = mul(&ret.m, xfmat);
            ret.scale *= xfsca;
        }
        return;
    }
    let (mut base, mut bs, mut k) = (*xfmat, xfsca, n);
    let (mut acc, mut accs) = (IDENT, 1.0);
    while k > 0 {
        if k & 1 == 1 {
            acc = mul(&acc, &base);
            accs *= bs;
        }
        base = mul(&base, &base);
        bs *= bs;
        k >>= 1;
    }
    ret.m = mul(&ret.m, &acc);
    ret.scale *= accs;
}

/// The largest `-i` count accepted.
pub const MAX_REPEAT: i64 = 100_000;

/// The largest number of copies all `-a` options of one command may make.
pub const MAX_COPIES: i64 = 10_000;

/// Parses a number as C's `atof` would for well-formed input; NaN and
/// infinities are not numbers here (a transform by them would make every
/// vertex NaN, far from the command that caused it).
pub(crate) fn parse_num(s: &str) -> Option<f64> {
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The per-object options of one `xform` run (after `-a` expansion).
#[derive(Clone, Debug, Default)]
pub(crate) struct XformRun {
    /// `-m`: new modifier for surfaces.
    pub newmod: Option<String>,
    /// `-n`: name prefix for surfaces.
    pub prefix: Option<String>,
    /// `-I`: invert surfaces.
    pub invert: bool,
    /// The transform.
    pub xf: Transform,
    /// The transform words, appended to function-file string arguments.
    pub xf_words: Vec<String>,
    /// The input files (none: the previous pipeline stage).
    pub files: Vec<String>,
}

/// Expands `-a` options into one argument list per copy (Radiance's
/// `doarray`, applied recursively for several `-a`).
pub(crate) fn expand_arrays(args: &[String]) -> Result<Vec<Vec<String>>, String> {
    let copies: i64 = args
        .windows(2)
        .filter(|w| w[0] == "-a")
        .map(|w| w[1].parse::<i64>().unwrap_or(1).max(1))
        .try_fold(1i64, |acc, n| acc.checked_mul(n))
        .unwrap_or(i64::MAX);
    if copies > MAX_COPIES {
        return Err(format!("-a makes {copies} copies, more than {MAX_COPIES}"));
    }
    expand(args)
}

fn expand(args: &[String]) -> Result<Vec<Vec<String>>, String> {
    let Some(ai) = args.iter().position(|a| a == "-a") else {
        return Ok(vec![args.to_vec()]);
    };
    let n: i64 = args
        .get(ai + 1)
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .ok_or_else(|| "missing count for -a option".to_string())?;
    let oldid = (1..args.len())
        .filter(|&i| args[i - 1] == "-n")
        .map(|i| args[i].clone())
        .next_back();
    let mut out = Vec::new();
    for k in 0..n {
        let newid = match &oldid {
            Some(o) => format!("{o}.{k}"),
            None => format!("a{k}"),
        };
        let mut av: Vec<String> = Vec::with_capacity(args.len() + 2);
        for (i, a) in args.iter().enumerate() {
            if i > 0 && args[i - 1] == "-n" {
                av.push(newid.clone());
            } else {
                av.push(a.clone());
            }
        }
        av[ai] = "-i".into();
        av[ai + 1] = k.to_string();
        if oldid.is_none() {
            av.splice(0..0, ["-n".to_string(), newid.clone()]);
        }
        out.extend(expand(&av)?);
    }
    Ok(out)
}

/// Parses one `xform` argument list (without the program name and without
/// `-a`) as Radiance's `main` in xform.c does.
pub(crate) fn parse_run(args: &[String]) -> Result<XformRun, String> {
    let mut run = XformRun::default();
    let mut a = 0;
    while a < args.len() {
        match args[a].as_str() {
            "-m" if a + 1 < args.len() => {
                a += 1;
                if run.newmod.is_none() {
                    run.newmod = Some(args[a].clone());
                }
            }
            "-n" if a + 1 < args.len() => {
                a += 1;
                run.prefix = Some(match run.prefix.take() {
                    None => args[a].clone(),
                    Some(p) => format!("{p}.{}", args[a]),
                });
            }
            "-c" | "-e" => {}
            "-I" => run.invert = !run.invert,
            "-f" => return Err("-f (argument file) is not supported".into()),
            _ => break,
        }
        a += 1;
    }
    let (xf, used) = Transform::parse(&args[a..]);
    run.xf = xf;
    run.xf_words = args[a..a + used].to_vec();
    let rest = &args[a + used..];
    if let Some(bad) = rest.iter().find(|w| w.starts_with('-')) {
        return Err(format!("command line error at '{bad}'"));
    }
    run.files = rest.to_vec();
    Ok(run)
}

fn inverse_type(kind: &str) -> &str {
    match kind {
        "cone" => "cup",
        "cup" => "cone",
        "sphere" => "bubble",
        "bubble" => "sphere",
        "cylinder" => "tube",
        "tube" => "cylinder",
        k => k,
    }
}

/// Applies one xform run to a primitive, as xform.c's per-type functions.
/// Argument lists of the wrong length pass through unchanged (the later
/// check reports them).
pub(crate) fn apply(run: &XformRun, p: &mut Primitive) {
    let info = type_info(&p.kind);
    let is_mod = info.is_some_and(|i| i.category.is_modifier());
    let xf = &run.xf;
    let reverse = (xf.scale < 0.0) != run.invert;
    let sca = xf.scale.abs();
    if !is_mod {
        if let Some(m) = &run.newmod {
            p.modifier = m.clone();
        }
        if let Some(pre) = &run.prefix {
            p.name = format!("{pre}.{}", p.name);
        }
        if run.invert {
            p.kind = inverse_type(&p.kind).to_string();
        }
    }
    let r = &mut p.reals;
    let pt = |r: &mut Vec<f64>, i: usize| {
        let q = xf.point([r[i], r[i + 1], r[i + 2]]);
        r[i..i + 3].copy_from_slice(&q);
    };
    let vc = |r: &mut Vec<f64>, i: usize| {
        let q = xf.vector([r[i], r[i + 1], r[i + 2]]);
        r[i..i + 3].copy_from_slice(&q);
    };
    match p.kind.as_str() {
        "polygon" if r.len().is_multiple_of(3) => {
            for i in (0..r.len()).step_by(3) {
                pt(r, i);
            }
            if reverse {
                let verts: Vec<[f64; 3]> = r.chunks(3).rev().map(|c| [c[0], c[1], c[2]]).collect();
                *r = verts.concat();
            }
        }
        "sphere" | "bubble" if r.len() == 4 => {
            pt(r, 0);
            r[3] *= sca;
        }
        "cone" | "cup" if r.len() == 8 => {
            pt(r, 0);
            pt(r, 3);
            r[6] *= sca;
            r[7] *= sca;
        }
        "cylinder" | "tube" if r.len() == 7 => {
            pt(r, 0);
            pt(r, 3);
            r[6] *= sca;
        }
        "ring" if r.len() == 8 => {
            pt(r, 0);
            vc(r, 3);
            if run.invert {
                for v in &mut r[3..6] {
                    *v = -*v;
                }
            }
            r[6] *= sca;
            r[7] *= sca;
        }
        "source" if r.len() == 4 => vc(r, 0),
        "glow" if r.len() == 4 => r[3] *= sca,
        "spotlight" if r.len() == 7 => vc(r, 4),
        "dielectric" if r.len() == 5 => {
            for v in &mut r[0..3] {
                *v = v.powf(1.0 / sca);
            }
        }
        "interface" if r.len() == 8 => {
            for i in [0, 1, 2, 4, 5, 6] {
                r[i] = r[i].powf(1.0 / sca);
            }
        }
        "mist" if r.len() > 2 => {
            for v in &mut r[0..3] {
                *v /= sca;
            }
        }
        "colortext" | "brighttext" | "mixtext" if r.len() >= 9 => {
            pt(r, 0);
            vc(r, 3);
            vc(r, 6);
        }
        _ => {
            if info.is_some_and(|i| i.takes_transform) && !run.xf_words.is_empty() {
                if run.xf_words[0] != "-i" {
                    p.strings.push("-i".into());
                    p.strings.push("1".into());
                }
                p.strings.extend(run.xf_words.iter().cloned());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn order_is_left_to_right() {
        let (t, n) = Transform::parse(&words("-rz 90 -t 1 0 0 file.rad"));
        assert_eq!(n, 6);
        // Rotate (1,0,0) to (0,1,0), then translate.
        assert!(close(t.point([1.0, 0.0, 0.0]), [1.0, 1.0, 0.0]));
        let (t, _) = Transform::parse(&words("-rx 90"));
        assert!(close(t.point([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
        let (t, _) = Transform::parse(&words("-ry 90"));
        assert!(close(t.point([0.0, 0.0, 1.0]), [1.0, 0.0, 0.0]));
        let (t, _) = Transform::parse(&words("-s 2 -mx"));
        assert_eq!(t.scale, -2.0);
        assert!(close(t.point([1.0, 1.0, 1.0]), [-2.0, 2.0, 2.0]));
    }

    #[test]
    fn iterate_repeats_what_follows() {
        let (t, n) = Transform::parse(&words("-t 0 0 1 -i 3 -t 1 0 0"));
        assert_eq!(n, 10);
        assert!(close(t.point([0.0; 3]), [3.0, 0.0, 1.0]));
    }

    #[test]
    fn arrays_expand_like_doarray() {
        let runs = expand_arrays(&words("-a 2 -t 1 0 0 -a 3 -rz 10 f.rad")).unwrap();
        assert_eq!(runs.len(), 6);
        let r = parse_run(&runs[5]).unwrap();
        assert_eq!(r.prefix.as_deref(), Some("a1.2"));
        assert_eq!(r.files, ["f.rad"]);
        assert!(expand_arrays(&words("-a x f")).is_err());
        assert!(expand_arrays(&words("-a 1000 -a 1000 f")).is_err());
        assert!(expand_arrays(&words("-a 100 -a 100 f")).is_ok());
        let (t, _) = Transform::parse(&words("-t 0 0 1 -i 1000 -t 1 0 0"));
        assert!(close(t.point([0.0; 3]), [1000.0, 0.0, 1.0]));
        let (t, n) = Transform::parse(&words("-i 10000000000 -t 1 0 0"));
        assert_eq!((t, n), (Transform::IDENTITY, 0));
    }
}
