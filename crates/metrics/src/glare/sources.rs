//! Glare sources as evalglare finds them: threshold pixels, grouping by
//! search angle, merging, peak extraction and zone splitting.
//!
//! This follows evalglare's `main` step for step, because the result (how
//! many sources, their solid angles and centroids) depends on the order in
//! which pixels are visited and merged:
//!
//! 1. First scan, `x` outer and `y` (from the bottom) inner: a pixel above
//!    the threshold joins the first already-marked source pixel found
//!    within the search angle (`-r`, default 0.2 rad, compared with twice
//!    the angle between the pixel directions), searching rows outward from
//!    the pixel's and each row outward from the middle of the previous
//!    row's reach; else it starts a new source.
//! 2. Second scan, repeated until nothing changes: a source pixel that
//!    sees (within the search angle) a pixel of a source with a larger
//!    solid angle moves its whole source into that one.
//! 3. Peak extraction (on by default, evalglare's `-y`): when any source
//!    pixel exceeds the limit (50000 cd/m2, `-Y`), the pixels above it are
//!    split out of their source into new ones (grouped within half the
//!    search angle), which are then merged among themselves as in step 2.
//! 4. With zones (`-l`, `-L`), source pixels inside zone 1 (and the ring
//!    of zone 2) are split into one new source per original source and
//!    zone.
//!
//! Sources are kept in evalglare's numbering (index 0 is "no source");
//! emptied sources stay in the list with no pixels.

use super::geometry::Geometry;

/// One glare source (evalglare's glare-info record).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Source {
    /// Number of pixels.
    pub pixels: f64,
    /// Centroid weighted by solid angle times luminance, `x` from the left (pixels).
    pub x: f64,
    /// Centroid weighted likewise, `y` from the bottom (pixels).
    pub y: f64,
    /// Solid-angle weighted average luminance (cd/m2).
    pub luminance: f64,
    /// Solid angle (sr).
    pub omega: f64,
    /// Lowest pixel luminance (not updated when pixels leave).
    pub lum_min: f64,
    /// Highest pixel luminance (not updated when pixels leave).
    pub lum_max: f64,
    /// Split source in zone 1 of this source (0: none yet; -1 marks a zone-1 piece).
    pub z1: i64,
    /// Split source in zone 2 of this source (0: none yet; -2 marks a zone-2 piece).
    pub z2: i64,
    /// Direct vertical illuminance of the source's pixels (lux).
    pub e_glare: f64,
}

/// The pixel-to-source assignment of one picture and its sources.
pub(crate) struct SourceMap<'a> {
    g: &'a Geometry,
    lum: &'a [f64],
    /// Source number of each pixel (0: none).
    pub gsn: Vec<usize>,
    /// Whether each pixel was above the threshold in the first scan.
    pgs: Vec<bool>,
    /// Sources, index 0 unused.
    pub sources: Vec<Source>,
}

impl<'a> SourceMap<'a> {
    pub fn new(g: &'a Geometry, lum: &'a [f64]) -> Self {
        SourceMap {
            g,
            lum,
            gsn: vec![0; lum.len()],
            pgs: vec![false; lum.len()],
            sources: vec![Source::default()],
        }
    }

    fn new_source(&mut self) -> usize {
        self.sources.push(Source {
            lum_min: f64::INFINITY,
            ..Source::default()
        });
        self.sources.len() - 1
    }

    /// evalglare's `add_pixel_to_gs`.
    fn add_pixel(&mut self, x: usize, y: usize, gsn: usize) {
        let i = self.g.index(x, y);
        let om = self.g.omega[i];
        let l = self.lum[i];
        let s = &mut self.sources[gsn];
        s.pixels += 1.0;
        let new_omega = s.omega + om;
        // Centroid weighted by omega L (evalglare 3), so weight = L omega.
        let (w_old, w_new) = (s.luminance * s.omega, s.luminance * s.omega + l * om);
        if w_new > 0.0 {
            s.x = (s.x * w_old + x as f64 * l * om) / w_new;
            s.y = (s.y * w_old + y as f64 * l * om) / w_new;
        }
        if new_omega > 0.0 {
            s.luminance = w_new / new_omega;
        }
        s.omega = new_omega;
        if l < s.lum_min {
            s.lum_min = l;
        }
        if l > s.lum_max {
            s.lum_max = l;
        }
        self.gsn[i] = gsn;
    }

    /// evalglare's `split_pixel_from_gs`: moves a pixel to source `new`.
    fn split_pixel(&mut self, x: usize, y: usize, new: usize) {
        let i = self.g.index(x, y);
        let old = self.gsn[i];
        let om = self.g.omega[i];
        let l = self.lum[i];
        let s = &mut self.sources[old];
        s.pixels -= 1.0;
        let new_omega = s.omega - om;
        let (w_old, w_new) = (s.luminance * s.omega, s.luminance * s.omega - l * om);
        if w_new > 0.0 {
            s.x = (s.x * w_old - x as f64 * l * om) / w_new;
            s.y = (s.y * w_old - y as f64 * l * om) / w_new;
        }
        if new_omega > 0.0 {
            s.luminance = w_new / new_omega;
        }
        s.omega = new_omega;
        self.add_pixel(x, y, new);
    }

    /// Twice the angle between two pixels, evalglare's search distance.
    #[inline]
    fn dist(&self, a: usize, b: usize) -> f64 {
        self.g.angle(a, b) * 2.0
    }

    /// evalglare's `find_near_pgs`. With `act == 0` (first scan) it returns
    /// the first source pixel found within `r`; else it merges the pixel's
    /// source into a larger one in `min..=max` nearby, if any, and returns
    /// the pixel's (new) source.
    fn find_near(
        &mut self,
        x: usize,
        y: usize,
        r: f64,
        act: usize,
        max: usize,
        min: usize,
    ) -> usize {
        let (w, h) = (self.g.width as i64, self.g.height as i64);
        let (x, y) = (x as i64, y as i64);
        let x_max = if act == 0 { x } else { w - 1 };
        let y_max = h - 1;
        let here = self.g.index(x as usize, y as usize);
        let old = self.gsn[here];
        let mut new = old;
        let mut change = false;
        let mut near = if act > 0 { old } else { 0 };
        for dy in [-1i64, 1] {
            let mut iy = if dy == -1 { y } else { y + 1 };
            let mut ixm = [x, x];
            let mut stop_y = false;
            while iy <= y_max && iy >= 0 {
                for (k, dx) in [-1i64, 1].into_iter().enumerate() {
                    let mut ix = (ixm[0] + ixm[1]) / 2;
                    let mut stop_x = false;
                    while ix <= x_max && ix >= 0 && !stop_x && !stop_y {
                        let other = self.g.index(ix as usize, iy as usize);
                        if self.dist(here, other) <= r {
                            let found = self.gsn[other];
                            if found > 0 {
                                if act == 0 {
                                    near = found;
                                    stop_x = true;
                                    stop_y = true;
                                } else if self.sources[old].omega < self.sources[found].omega
                                    && self.sources[found].omega > self.sources[new].omega
                                    && found >= min
                                    && found <= max
                                {
                                    new = found;
                                    change = true;
                                    stop_x = true;
                                    stop_y = true;
                                }
                            }
                        } else {
                            ixm[k] = ix - dx;
                            stop_x = true;
                        }
                        ix += dx;
                    }
                }
                iy += dy;
            }
        }
        if change {
            let s = &mut self.sources[old];
            s.luminance = 0.0;
            s.omega = 0.0;
            s.pixels = 0.0;
            s.lum_max = 0.0;
            near = new;
            for xx in 0..self.g.width {
                for yy in 0..self.g.height {
                    if self.gsn[self.g.index(xx, yy)] == old {
                        self.add_pixel(xx, yy, new);
                    }
                }
            }
        }
        near
    }

    /// evalglare's `find_split`: a source in `start..=end` within `r` of
    /// the pixel, else 0.
    fn find_split(&self, x: usize, y: usize, r: f64, start: usize, end: usize) -> usize {
        // evalglare bounds x by the picture's height; bounded by both here.
        let x_max = self.g.width.min(self.g.height) as i64 - 1;
        let y_max = self.g.height as i64 - 1;
        let (x, y) = (x as i64, y as i64);
        let here = self.g.index(x as usize, y as usize);
        let mut found = 0;
        for dy in [-1i64, 1] {
            let mut iy = if dy == -1 { y } else { y + 1 };
            while iy <= y_max && iy >= 0 {
                let mut out_r = false;
                for dx in [-1i64, 1] {
                    let mut ix = if dx == -1 { x } else { x + 1 };
                    while ix <= x_max && ix >= 0 {
                        let other = self.g.index(ix as usize, iy as usize);
                        if self.dist(here, other) <= r {
                            out_r = true;
                            let s = self.gsn[other];
                            if s >= start && s <= end {
                                found = s;
                            }
                        } else {
                            ix = -99;
                        }
                        ix += dx;
                    }
                }
                if !out_r {
                    iy = -99;
                }
                iy += dy;
            }
        }
        found
    }

    /// Steps 1 and 2: sources of the pixels above `threshold` (cd/m2).
    /// Returns the highest source pixel luminance.
    pub fn detect(&mut self, threshold: f64, r: f64, second_scan: bool) -> f64 {
        let (w, h) = (self.g.width, self.g.height);
        let mut lum_total_max = 0.0f64;
        for x in 0..w {
            for y in 0..h {
                let i = self.g.index(x, y);
                if !self.g.valid[i] {
                    continue;
                }
                let l = self.lum[i];
                if l > threshold {
                    lum_total_max = lum_total_max.max(l);
                    let max = self.sources.len() - 1;
                    let mut s = self.find_near(x, y, r, 0, max, 1);
                    if s == 0 {
                        s = self.new_source();
                    }
                    self.gsn[i] = s;
                    self.pgs[i] = true;
                    self.add_pixel(x, y, s);
                } else {
                    self.pgs[i] = false;
                }
            }
        }
        let mut change = second_scan;
        while change {
            change = false;
            for x in 0..w {
                for y in 0..h {
                    let i = self.g.index(x, y);
                    let before = self.gsn[i];
                    if x > 1 && x + 2 < w && y > 1 && y + 2 < h {
                        let same = [
                            (-1i64, 0i64),
                            (1, 0),
                            (0, -1),
                            (0, 1),
                            (-1, -1),
                            (1, -1),
                            (-1, 1),
                            (1, 1),
                        ]
                        .iter()
                        .all(|&(dx, dy)| {
                            let j = self
                                .g
                                .index((x as i64 + dx) as usize, (y as i64 + dy) as usize);
                            self.gsn[j] == before
                        });
                        if same {
                            continue;
                        }
                    }
                    if self.g.valid[i] && before > 0 {
                        let max = self.sources.len() - 1;
                        let s = self.find_near(x, y, r, before, max, 1);
                        if s != before {
                            change = true;
                        }
                    }
                }
            }
        }
        lum_total_max
    }

    /// Step 3: splits pixels at or above `limit` into their own sources.
    pub fn extract_peaks(&mut self, limit: f64, r: f64) {
        let (w, h) = (self.g.width, self.g.height);
        let r_split = r / 2.0;
        let i_max = self.sources.len() - 1;
        for i in 0..=i_max {
            if self.sources[i].pixels <= 0.0 {
                continue;
            }
            let start = self.sources.len();
            if self.sources[i].lum_max >= limit {
                for x in 0..w {
                    for y in 0..h {
                        let p = self.g.index(x, y);
                        if self.g.valid[p] && self.lum[p] >= limit && self.gsn[p] == i {
                            let mut split = if start == self.sources.len() {
                                self.new_source()
                            } else {
                                self.find_split(x, y, r_split, start, self.sources.len() - 1)
                            };
                            if split == 0 {
                                split = self.new_source();
                            }
                            self.split_pixel(x, y, split);
                        }
                    }
                }
            }
            let mut change = true;
            while change {
                change = false;
                for x in 0..w {
                    for y in 0..h {
                        let p = self.g.index(x, y);
                        let before = self.gsn[p];
                        if before >= start && self.g.valid[p] && before > 0 {
                            let max = self.sources.len() - 1;
                            let s = self.find_near(x, y, r, before, max, start);
                            if s != before {
                                change = true;
                            }
                        }
                    }
                }
            }
        }
    }

    /// Direct vertical illuminance of each source (and their sum).
    pub fn direct_illuminance(&mut self) -> f64 {
        let mut total = 0.0;
        for x in 0..self.g.width {
            for y in 0..self.g.height {
                let p = self.g.index(x, y);
                let s = self.gsn[p];
                if self.g.valid[p] && s > 0 {
                    let d = self.g.cos[p] * self.g.omega[p] * self.lum[p];
                    self.sources[s].e_glare += d;
                    total += d;
                }
            }
        }
        total
    }

    /// Step 4: splits source pixels by zone; returns the luminance samples
    /// and `(omega, sum omega L)` of zone 1 and zone 2.
    pub fn split_zones(&mut self, zone: &super::Zones) -> ZoneSamples {
        let mut out = ZoneSamples::default();
        let centre = self.g.index(zone.x, zone.y);
        for x in 0..self.g.width {
            for y in 0..self.g.height {
                let p = self.g.index(x, y);
                if !self.g.valid[p] {
                    continue;
                }
                let r = self.dist(p, centre);
                let l = self.lum[p];
                let act = self.gsn[p];
                let om = self.g.omega[p];
                if r <= zone.inner {
                    out.z1.push((l, om));
                    if act > 0 {
                        if self.sources[act].z1 == 0 {
                            let n = self.new_source();
                            self.sources[act].z1 = n as i64;
                            self.sources[n].z1 = -1;
                            self.sources[n].z2 = -1;
                        }
                        let to = self.sources[act].z1 as usize;
                        self.split_pixel(x, y, to);
                    }
                }
                if let Some(outer) = zone.outer {
                    if r > zone.inner && r <= outer {
                        out.z2.push((l, om));
                        if act > 0 {
                            if self.sources[act].z2 == 0 {
                                let n = self.new_source();
                                self.sources[act].z2 = n as i64;
                                self.sources[n].z1 = -2;
                                self.sources[n].z2 = -2;
                            }
                            let to = self.sources[act].z2 as usize;
                            self.split_pixel(x, y, to);
                        }
                    }
                }
            }
        }
        out
    }
}

/// Pixel luminances and solid angles of the zones.
#[derive(Default)]
pub(crate) struct ZoneSamples {
    pub z1: Vec<(f64, f64)>,
    pub z2: Vec<(f64, f64)>,
}
