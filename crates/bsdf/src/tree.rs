//! Tensor trees (LBNL/Shirley-Chiu): parsing, lookup, slices and sampling.
//!
//! A tree is nested braces: a branch has 2^ndim children and child bit i is
//! set when coordinate i >= 0.5 (the coordinate is then doubled, minus one);
//! a leaf is a grid of 2^(ndim*k) values whose last coordinate varies
//! fastest. No interpolation: a lookup returns the value of the cell.
//!
//! Coordinates (Radiance's `SDqueryTre`), with both vectors pointing away
//! from the surface and the incident one on the component's incident side:
//! - TensorTree4: Shirley-Chiu disk-to-square of (-in.x, -in.y), then of
//!   (out.x, out.y);
//! - TensorTree3 (isotropic): (0.5 - 1e-6) - 0.5 |in.xy|, then the outgoing
//!   vector rotated about z by -atan2(-in.y, -in.x), mapped to the square.
//!   Only the half with the first coordinate below 0.5 is used.

use std::f64::consts::{FRAC_PI_4, PI};
use std::path::Path;

use crate::error::{BsdfError, ErrorKind};

/// Deepest branch nesting accepted: 2^-40 of the square is far below any
/// real tree (genBSDF writes 5 to 7 levels), and it bounds recursion.
pub const MAX_DEPTH: usize = 40;

/// Radiance's FTINY, used in the isotropic incident coordinate.
const FTINY: f64 = 1e-6;

/// A tensor-tree node.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// 2^ndim children.
    Branch(Vec<Node>),
    /// A grid of 2^(ndim * log2) values, last coordinate fastest.
    Grid {
        /// log2 of the resolution per coordinate (0: one value).
        log2: u32,
        /// The values.
        values: Vec<f32>,
    },
}

/// A tensor tree of 3 (isotropic) or 4 (anisotropic) coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct TensorTree {
    /// 3 or 4.
    pub ndim: usize,
    /// The root node.
    pub root: Node,
}

/// A cell of a 2D slice of the tree: the outgoing square coordinates of its
/// corner, its width and its value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceCell {
    /// Lower corner in the outgoing unit square.
    pub min: [f64; 2],
    /// Width (the cell is square).
    pub size: f64,
    /// BSDF value in the cell.
    pub value: f32,
}

/// Radiance's `SDdisk2square`: unit disk point to the unit square.
pub fn disk_to_square(x: f64, y: f64) -> [f64; 2] {
    let r = (x * x + y * y).sqrt();
    let mut phi = y.atan2(x);
    if phi < -FRAC_PI_4 {
        phi += 2.0 * PI;
    }
    let (a, b);
    if phi < FRAC_PI_4 {
        a = r;
        b = phi * a / FRAC_PI_4;
    } else if phi < 3.0 * FRAC_PI_4 {
        b = r;
        a = -(phi - PI / 2.0) * b / FRAC_PI_4;
    } else if phi < 5.0 * FRAC_PI_4 {
        a = -r;
        b = (phi - PI) * a / FRAC_PI_4;
    } else {
        b = -r;
        a = -(phi - 3.0 * PI / 2.0) * b / FRAC_PI_4;
    }
    [(a + 1.0) * 0.5, (b + 1.0) * 0.5]
}

/// Radiance's `SDsquare2disk`: unit square point to the unit disk.
pub fn square_to_disk(sx: f64, sy: f64) -> [f64; 2] {
    let a = 2.0 * sx - 1.0;
    let b = 2.0 * sy - 1.0;
    let (r, phi);
    if a > -b {
        if a > b {
            r = a;
            phi = FRAC_PI_4 * (b / a);
        } else {
            r = b;
            phi = FRAC_PI_4 * (2.0 - a / b);
        }
    } else if a < b {
        r = -a;
        phi = FRAC_PI_4 * (4.0 + b / a);
    } else {
        r = -b;
        phi = if b != 0.0 {
            FRAC_PI_4 * (6.0 - a / b)
        } else {
            0.0
        };
    }
    [r * phi.cos(), r * phi.sin()]
}

/// Rotates `v` about +z by `angle` (Radiance's `spinvector` about z).
fn spin_z(v: [f64; 3], angle: f64) -> [f64; 3] {
    if angle == 0.0 {
        return v;
    }
    let (s, c) = angle.sin_cos();
    [v[0] * c - v[1] * s, v[1] * c + v[0] * s, v[2]]
}

impl TensorTree {
    /// Parses the brace-encoded tree of `<ScatteringData>`; `offset` is the
    /// byte offset of the text in the file. Negative values become 0.
    pub fn parse(file: &Path, text: &str, offset: u64, ndim: usize) -> Result<Self, BsdfError> {
        let mut p = TreeParser {
            file,
            text: text.as_bytes(),
            src: text,
            pos: 0,
            offset,
            ndim,
        };
        p.skip_ws();
        if p.pos >= p.text.len() {
            return Err(p.err(ErrorKind::Empty));
        }
        let root = p.node(0)?;
        p.skip_ws();
        if p.pos < p.text.len() {
            return Err(p.err(ErrorKind::Tree("extra characters after the tree".into())));
        }
        Ok(Self { ndim, root })
    }

    /// Value at a point of the unit hypercube (Radiance's `SDlookupTre`).
    /// Also returns the cell: its lower corner and width.
    pub fn lookup(&self, pos: &[f64]) -> (f32, [f64; 4], f64) {
        let nd = self.ndim;
        let mut p = [0.0; 4];
        p[..nd].copy_from_slice(&pos[..nd]);
        let mut corner = [0.0; 4];
        let mut size = 1.0;
        let mut node = &self.root;
        loop {
            match node {
                Node::Branch(children) => {
                    let mut n = 0;
                    size *= 0.5;
                    for i in 0..nd {
                        let s = 2.0 * p[i];
                        let t = (s >= 1.0) as usize;
                        n |= t << i;
                        p[i] = s - t as f64;
                        corner[i] += t as f64 * size;
                    }
                    node = &children[n];
                }
                Node::Grid { log2, values } => {
                    if *log2 == 0 {
                        return (values[0], corner, size);
                    }
                    let res = 1usize << log2;
                    let mut n = 0;
                    let mut t = 0;
                    let cell = size / res as f64;
                    for i in (0..nd).rev() {
                        let k = ((res as f64 * p[i]) as usize).min(res - 1);
                        n += k << t;
                        t += log2;
                        corner[i] += k as f64 * cell;
                    }
                    return (values[n], corner, cell);
                }
            }
        }
    }

    /// Grid position for a pair of vectors already oriented for this tree
    /// (incident on the incident side); see the module doc.
    pub fn grid_position(&self, inc: [f64; 3], out: [f64; 3]) -> [f64; 4] {
        if self.ndim == 3 {
            let r = spin_z(out, -(-inc[1]).atan2(-inc[0]));
            let s = disk_to_square(r[0], r[1]);
            [
                (0.5 - FTINY) - 0.5 * (inc[0] * inc[0] + inc[1] * inc[1]).sqrt(),
                s[0],
                s[1],
                0.0,
            ]
        } else {
            let a = disk_to_square(-inc[0], -inc[1]);
            let b = disk_to_square(out[0], out[1]);
            [a[0], a[1], b[0], b[1]]
        }
    }

    /// Incident coordinates alone (the first ndim - 2 of the grid position).
    pub fn incident_coords(&self, inc: [f64; 3]) -> [f64; 2] {
        if self.ndim == 3 {
            let c = (0.5 - FTINY) - 0.5 * (inc[0] * inc[0] + inc[1] * inc[1]).sqrt();
            [c, c]
        } else {
            disk_to_square(-inc[0], -inc[1])
        }
    }

    /// Tree value for oriented vectors.
    pub fn value(&self, inc: [f64; 3], out: [f64; 3]) -> f32 {
        let g = self.grid_position(inc, out);
        self.lookup(&g[..self.ndim]).0
    }

    /// The 2D slice of output cells for fixed incident coordinates `ic`
    /// (the first ndim - 2 coordinates), or, when `reverse`, for fixed
    /// last two coordinates (the outgoing ones) with the first two free:
    /// the slice Radiance uses for reciprocity. Cells come in tree order.
    pub fn slice(&self, ic: [f64; 2], reverse: bool) -> Vec<SliceCell> {
        let nd = self.ndim;
        let nic = nd - 2;
        let mut fixed = [None; 4];
        if reverse {
            fixed[2] = Some(ic[0]);
            fixed[3] = Some(ic[1]);
        } else {
            for (i, f) in fixed.iter_mut().enumerate().take(nic) {
                *f = Some(ic[i]);
            }
        }
        let free: [usize; 2] = if reverse { [0, 1] } else { [nic, nic + 1] };
        let mut out = Vec::new();
        slice_rec(&self.root, nd, &fixed, free, [0.0; 4], 1.0, &mut out);
        out
    }

    /// Smallest value in the tree (for isotropic trees, in the used half).
    pub fn min_value(&self) -> f32 {
        fn rec(n: &Node, used_half_only: bool) -> f32 {
            match n {
                Node::Branch(c) => c
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| !used_half_only || i & 1 == 0)
                    .map(|(_, c)| rec(c, false))
                    .fold(f32::INFINITY, f32::min),
                Node::Grid { log2, values } => {
                    let take = if used_half_only && *log2 > 0 {
                        values.len() / 2
                    } else {
                        values.len()
                    };
                    values[..take].iter().copied().fold(f32::INFINITY, f32::min)
                }
            }
        }
        rec(&self.root, self.ndim == 3)
    }

    /// Subtracts `v` from every value, clamping at 0 (Radiance's
    /// `SDsubtractTreVal`).
    pub fn subtract(&mut self, v: f32) {
        fn rec(n: &mut Node, v: f32) {
            match n {
                Node::Branch(c) => c.iter_mut().for_each(|c| rec(c, v)),
                Node::Grid { values, .. } => values.iter_mut().for_each(|x| {
                    *x -= v;
                    if *x < 0.0 {
                        *x = 0.0;
                    }
                }),
            }
        }
        rec(&mut self.root, v)
    }

    /// Number of nodes and of values (for the flat layout and reports).
    pub fn counts(&self) -> (usize, usize) {
        fn rec(n: &Node) -> (usize, usize) {
            match n {
                Node::Branch(c) => c
                    .iter()
                    .map(rec)
                    .fold((1, 0), |a, b| (a.0 + b.0, a.1 + b.1)),
                Node::Grid { values, .. } => (1, values.len()),
            }
        }
        rec(&self.root)
    }

    /// Width of the smallest cell.
    pub fn smallest_cell(&self) -> f64 {
        fn rec(n: &Node) -> f64 {
            match n {
                Node::Branch(c) => 0.5 * c.iter().map(rec).fold(1.0, f64::min),
                Node::Grid { log2, .. } => 1.0 / (1u64 << log2) as f64,
            }
        }
        rec(&self.root)
    }
}

fn slice_rec(
    node: &Node,
    nd: usize,
    fixed: &[Option<f64>; 4],
    free: [usize; 2],
    corner: [f64; 4],
    size: f64,
    out: &mut Vec<SliceCell>,
) {
    match node {
        Node::Branch(children) => {
            let half = 0.5 * size;
            for (n, child) in children.iter().enumerate() {
                let mut c = corner;
                let mut keep = true;
                for i in 0..nd {
                    let hi = n >> i & 1 == 1;
                    if hi {
                        c[i] += half;
                    }
                    if let Some(p) = fixed[i] {
                        let in_hi = p >= corner[i] + half;
                        if in_hi != hi {
                            keep = false;
                            break;
                        }
                    }
                }
                if keep {
                    slice_rec(child, nd, fixed, free, c, half, out);
                }
            }
        }
        Node::Grid { log2, values } => {
            let res = 1usize << log2;
            let cell = size / res as f64;
            let mut idx = [0usize; 4];
            for i in 0..nd {
                if let Some(p) = fixed[i] {
                    let k = ((p - corner[i]) / cell) as usize;
                    idx[i] = k.min(res - 1);
                }
            }
            for a in 0..res {
                for b in 0..res {
                    idx[free[0]] = a;
                    idx[free[1]] = b;
                    let mut n = 0;
                    for &k in idx.iter().take(nd) {
                        n = (n << log2) + k;
                    }
                    out.push(SliceCell {
                        min: [
                            corner[free[0]] + a as f64 * cell,
                            corner[free[1]] + b as f64 * cell,
                        ],
                        size: cell,
                        value: values[n],
                    });
                }
            }
        }
    }
}

struct TreeParser<'a> {
    file: &'a Path,
    text: &'a [u8],
    src: &'a str,
    pos: usize,
    offset: u64,
    ndim: usize,
}

impl TreeParser<'_> {
    fn err(&self, kind: ErrorKind) -> BsdfError {
        BsdfError::new(
            self.file,
            "ScatteringData",
            self.offset + self.pos as u64,
            kind,
        )
    }

    fn skip_ws(&mut self) {
        while self.pos < self.text.len() && self.text[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn eat_comma(&mut self) {
        self.skip_ws();
        if self.pos < self.text.len() && self.text[self.pos] == b',' {
            self.pos += 1;
        }
    }

    fn node(&mut self, depth: usize) -> Result<Node, BsdfError> {
        self.skip_ws();
        if self.pos >= self.text.len() || self.text[self.pos] != b'{' {
            return Err(self.err(ErrorKind::Tree("missing '{'".into())));
        }
        if depth > MAX_DEPTH {
            return Err(self.err(ErrorKind::Tree(format!(
                "branches nested deeper than {MAX_DEPTH}"
            ))));
        }
        self.pos += 1;
        self.skip_ws();
        let node = if self.pos < self.text.len() && self.text[self.pos] == b'{' {
            let n = 1 << self.ndim;
            let mut children = Vec::with_capacity(n);
            for _ in 0..n {
                children.push(self.node(depth + 1)?);
            }
            Node::Branch(children)
        } else {
            let start = self.pos;
            let mut values = Vec::new();
            loop {
                self.skip_ws();
                if self.pos >= self.text.len() {
                    return Err(self.err(ErrorKind::Tree("missing '}' (truncated tree)".into())));
                }
                let c = self.text[self.pos];
                if c == b'}' {
                    break;
                }
                if c == b'{' {
                    return Err(self.err(ErrorKind::Tree("unexpected '{' among values".into())));
                }
                let t0 = self.pos;
                while self.pos < self.text.len() {
                    let c = self.text[self.pos];
                    if c.is_ascii_whitespace() || c == b',' || c == b'}' || c == b'{' {
                        break;
                    }
                    self.pos += 1;
                }
                let tok = &self.src[t0..self.pos];
                let v: f64 = tok
                    .parse()
                    .ok()
                    // the values are kept as f32: 1e39 would become infinite
                    .filter(|v: &f64| v.is_finite() && (*v as f32).is_finite())
                    .ok_or_else(|| {
                        BsdfError::new(
                            self.file,
                            "ScatteringData",
                            self.offset + t0 as u64,
                            ErrorKind::BadNumber(tok.chars().take(40).collect()),
                        )
                    })?;
                values.push(v.max(0.0) as f32);
                self.eat_comma();
            }
            let n = values.len();
            let mut log2 = None;
            let mut k = 0u32;
            while (k as usize) * self.ndim < usize::BITS as usize - 1 {
                let size = 1usize << (k as usize * self.ndim);
                if size == n {
                    log2 = Some(k);
                    break;
                }
                if size > n {
                    break;
                }
                k += 1;
            }
            let Some(log2) = log2 else {
                return Err(BsdfError::new(
                    self.file,
                    "ScatteringData",
                    self.offset + start as u64,
                    ErrorKind::Tree(format!(
                        "a leaf has {n} values, not a power of 2^{}",
                        self.ndim
                    )),
                ));
            };
            Node::Grid { log2, values }
        };
        self.skip_ws();
        if self.pos >= self.text.len() || self.text[self.pos] != b'}' {
            return Err(self.err(ErrorKind::Tree("missing '}'".into())));
        }
        self.pos += 1;
        self.eat_comma();
        Ok(node)
    }
}
