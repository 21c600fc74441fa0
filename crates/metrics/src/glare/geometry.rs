//! Pixel geometry of a view as evalglare sees it: each pixel's direction,
//! solid angle and validity, computed once per view and image size and
//! reused for every image of that view (every hour of a year).
//!
//! Conventions (evalglare's, from its pictool.c): pixel `(x, y)` has `x`
//! from the left and `y` from the BOTTOM (scanline `h - 1 - y` of the
//! file). Its direction is the view ray through the pixel centre. Its
//! solid angle is the spherical quadrilateral of its four corner rays
//! (the sum of the angles between the four edge planes, less 2 pi); a
//! pixel with any corner outside a fisheye's circle gets 0 and is not
//! evaluated. As in pictool's `pict_get_sangle`, the solid angle of
//! `(x, y)` is computed at the vertically mirrored position, which is the
//! same for every view symmetric about its horizontal midline (all views
//! without `-vl`). An angular fisheye's pixels behind the view direction
//! are not evaluated either.

use daylight_scene::view::{View, ViewSetup, ViewType};

use crate::error::{MetricsError, Result};

/// Directions, solid angles and validity of every pixel of a view.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// Pixels per scanline.
    pub width: usize,
    /// Scanlines.
    pub height: usize,
    /// Unit view direction.
    pub vdir: [f64; 3],
    /// Unit view up vector (as given, not made perpendicular).
    pub vup: [f64; 3],
    /// Direction of pixel `x + y * width` (`y` from the bottom); zero where
    /// the pixel centre has no ray.
    pub dir: Vec<[f64; 3]>,
    /// Solid angle of each pixel (sr), 0 where not evaluated.
    pub omega: Vec<f64>,
    /// Whether each pixel takes part in the evaluation.
    pub valid: Vec<bool>,
    /// `dot(vdir, dir)` of each pixel, the cosine weight of Ev.
    pub cos: Vec<f64>,
    /// Whether the view is an angular fisheye (`-vta`).
    pub angular: bool,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = dot(a, a).sqrt();
    (l > 0.0 && l.is_finite()).then(|| a.map(|v| v / l))
}

impl Geometry {
    /// The geometry of a `width x height` picture of `view`. Parallel views
    /// are refused, as evalglare refuses them.
    pub fn new(view: &View, width: usize, height: usize) -> Result<Geometry> {
        if view.kind == ViewType::Parallel {
            return Err(MetricsError::view(
                "wrong view type: glare needs a fisheye or perspective view, not parallel (-vtl)",
            ));
        }
        if width == 0 || height == 0 {
            return Err(MetricsError::dimensions(format!(
                "picture of {width} x {height} pixels"
            )));
        }
        let setup = view
            .setup()
            .map_err(|e| MetricsError::view(e.to_string()))?;
        let vdir = setup.vdir;
        let vup = normalize(view.vup).ok_or_else(|| MetricsError::view("zero view up vector"))?;
        let ray = |lx: f64, ly: f64| -> Option<[f64; 3]> { setup.ray(lx, ly).map(|r| r.dir) };
        let n = width * height;
        let (wf, hf) = (width as f64, height as f64);
        let mut dir = vec![[0.0; 3]; n];
        let mut has = vec![false; n];
        let mut omega = vec![0.0; n];
        for y in 0..height {
            for x in 0..width {
                let i = x + y * width;
                if let Some(d) = ray((x as f64 + 0.5) / wf, (y as f64 + 0.5) / hf) {
                    dir[i] = d;
                    has[i] = true;
                }
                // pictool's pict_get_sangle: at the mirrored scanline.
                let cy = (height - 1 - y) as f64;
                omega[i] = solid_angle(&setup, (x as f64) / wf, cy / hf, 1.0 / wf, 1.0 / hf);
            }
        }
        let angular = view.kind == ViewType::Angular;
        let mut valid = vec![false; n];
        let mut cos = vec![0.0; n];
        for i in 0..n {
            cos[i] = dot(vdir, dir[i]);
            valid[i] = has[i] && (!angular || cos[i] >= 0.0) && omega[i] > 0.0;
        }
        Ok(Geometry {
            width,
            height,
            vdir,
            vup,
            dir,
            omega,
            valid,
            cos,
            angular,
        })
    }

    /// Index of evalglare pixel `(x, y)` (`y` from the bottom).
    #[inline]
    pub fn index(&self, x: usize, y: usize) -> usize {
        x + y * self.width
    }

    /// Index into a picture stored top scanline first (an [`crate::hdr::HdrImage`],
    /// a row of a view matrix) of evalglare pixel `(x, y)`.
    #[inline]
    pub fn picture_index(&self, x: usize, y: usize) -> usize {
        x + (self.height - 1 - y) * self.width
    }

    /// The angle between the directions of pixels `a` and `b` (radians).
    #[inline]
    pub fn angle(&self, a: usize, b: usize) -> f64 {
        dot(self.dir[a], self.dir[b]).clamp(-1.0, 1.0).acos()
    }

    /// Guth's position index of the direction at pixel `(x, y)` (truncated
    /// to whole pixels, as evalglare looks it up), with Iwata's formula
    /// below the line of sight, capped at 16 (evalglare's `get_posindex`).
    pub fn position_index(&self, x: f64, y: f64) -> f64 {
        let xi = (x as i64).clamp(0, self.width as i64 - 1) as usize;
        let yi = (y as i64).clamp(0, self.height as i64 - 1) as usize;
        position_index(self.vdir, self.vup, self.dir[self.index(xi, yi)])
    }
}

/// Guth's position index for direction `d` in a view `vdir`, `vup`
/// (evalglare's `get_posindex` with its constants).
pub fn position_index(vdir: [f64; 3], vup: [f64; 3], d: [f64; 3]) -> f64 {
    // pictool's ortho_coord: hv = vdir x vup, vv = vdir x hv.
    let hv = cross(vdir, vup);
    let vv = cross(vdir, hv);
    let mut phi = dot(vv, d).clamp(-1.0, 1.0).acos() - std::f64::consts::FRAC_PI_2;
    let mut teta = std::f64::consts::FRAC_PI_2 - dot(hv, d).clamp(-1.0, 1.0).acos();
    let mut sigma = dot(vdir, d).clamp(-1.0, 1.0).acos();
    let tau = {
        let c = sigma.cos();
        let h = normalize([0, 1, 2].map(|k| d[k] / c - vdir[k]));
        match h {
            Some(h) => dot(vup, h).clamp(-1.0, 1.0).acos(),
            None => 0.0,
        }
    };
    // evalglare's own (rounded) pi, kept so the index matches it.
    #[allow(clippy::approx_constant)]
    let deg = 180.0 / 3.1415927;
    if phi == 0.0 {
        phi = 0.00001;
    }
    if sigma <= 0.0 {
        sigma = -sigma;
    }
    if teta == 0.0 {
        teta = 0.0001;
    }
    let tau = tau * deg;
    let sigma = sigma * deg;
    let mut p = ((35.2 - 0.31889 * tau - 1.22 * (-2.0 * tau / 9.0).exp()) / 1000.0 * sigma
        + (21.0 + 0.26667 * tau - 0.002963 * tau * tau) / 100000.0 * sigma * sigma)
        .exp();
    if phi < 0.0 {
        let d = 1.0 / phi.tan();
        let s = teta.tan() / phi.tan();
        let mut r = (1.0 / d * 1.0 / d + s * s / d / d).sqrt();
        let mut fact = 0.8;
        if r > 0.6 {
            fact = 1.2;
        }
        if r > 3.0 {
            fact = 1.2;
            r = 3.0;
        }
        p = 1.0 + fact * r;
    }
    p.min(16.0)
}

/// Solid angle of the image rectangle with lower-left corner `(lx, ly)` and
/// size `(dx, dy)` in view coordinates: the spherical quadrilateral of its
/// corner rays; 0 when a corner has no ray.
fn solid_angle(setup: &ViewSetup, lx: f64, ly: f64, dx: f64, dy: f64) -> f64 {
    let corners = [(lx, ly), (lx, ly + dy), (lx + dx, ly + dy), (lx + dx, ly)];
    let mut c = [[0.0; 3]; 4];
    for (k, &(x, y)) in corners.iter().enumerate() {
        match setup.ray(x, y) {
            Some(r) => c[k] = r.dir,
            None => return 0.0,
        }
    }
    let mut n = [[0.0; 3]; 4];
    for k in 0..4 {
        let e1 = c[k];
        let e2 = c[(k + 1) % 4];
        let edge = [e2[0] - e1[0], e2[1] - e1[1], e2[2] - e1[2]];
        match normalize(cross(e1, edge)) {
            Some(v) => n[k] = v,
            None => return 0.0,
        }
    }
    let mut ang = 0.0;
    for k in 0..4 {
        let a = dot(n[k], n[(k + 1) % 4]).clamp(-1.0, 1.0).acos().abs();
        ang += std::f64::consts::PI - a;
    }
    ang -= 2.0 * std::f64::consts::PI;
    if !(0.0..=2.0 * std::f64::consts::PI).contains(&ang) {
        return 0.0;
    }
    ang
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_angular_fisheye_covers_two_pi() {
        let v = View::from_args("-vta -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180").unwrap();
        let g = Geometry::new(&v, 200, 200).unwrap();
        let total: f64 = (0..g.omega.len())
            .filter(|&i| g.valid[i])
            .map(|i| g.omega[i])
            .sum();
        // Rim pixels with a corner outside the circle are dropped, those
        // whose centre is ahead count whole: close to 2 pi.
        assert!((total - 2.0 * std::f64::consts::PI).abs() < 0.02, "{total}");
        // A uniform field of luminance L gives E = pi L (cosine-weighted).
        let e: f64 = (0..g.omega.len())
            .filter(|&i| g.valid[i])
            .map(|i| g.omega[i] * g.cos[i])
            .sum();
        assert!((e - std::f64::consts::PI).abs() < 0.01, "{e}");
    }

    #[test]
    fn position_index_is_one_ahead_and_grows_away() {
        let (vd, vu) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        let p0 = position_index(vd, vu, [0.0, 1.0, 0.0]);
        assert!((p0 - 1.0).abs() < 1e-3, "{p0}");
        let up30 = position_index(vd, vu, [0.0, 30f64.to_radians().cos(), 0.5]);
        let up60 = position_index(vd, vu, [0.0, 0.5, 60f64.to_radians().sin()]);
        assert!(up30 > 1.5 && up60 > up30, "{up30} {up60}");
        assert!(position_index(vd, vu, [0.0, 0.01, 0.9999]) <= 16.0);
        // Below the line of sight: Iwata, 1 + 1.2 r with r capped at 3.
        let down = position_index(vd, vu, [0.0, 0.5, -60f64.to_radians().sin()]);
        assert!((down - (1.0 + 1.2 * 60f64.to_radians().tan().min(3.0))).abs() < 1e-6);
    }

    #[test]
    fn parallel_views_are_refused() {
        let v = View::from_args("-vtl -vh 2 -vv 2").unwrap();
        assert!(Geometry::new(&v, 4, 4).is_err());
    }
}
