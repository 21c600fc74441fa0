//! Glare from luminance pictures, as Radiance's evalglare computes it.
//!
//! One evaluation ([`evaluate`]) takes a picture's luminances and its view
//! geometry ([`Geometry`], computed once per view and size) and returns
//! what evalglare prints with `-d`: the vertical eye illuminance Ev (sum
//! of L cos(theta) omega over the evaluated pixels), the average and
//! background luminance, the glare sources ([`sources`]), Guth's position
//! index of each, and the daylight glare probability
//!
//! DGP = 5.87e-5 Ev + 0.092 log10(1 + sum L_s^2 omega_s / (Ev^1.87 P_s^2)) + 0.159,
//!
//! capped at 1 and multiplied, when Ev < 1000 lux, by the low-light
//! correction exp(0.024 Ev - 4) / (1 + exp(0.024 Ev - 4))
//! (docs/conventions.md, "Glare"; an option, on by default: evalglare 3.06
//! no longer applies it). Also the band statistics (`-B`), zones (`-l`,
//! `-L`), UGR and DGI.
//!
//! The threshold follows evalglare's `-b`: a value above 100 is a
//! luminance in cd/m2 (default 2000, as evalglare 3); otherwise it is a
//! factor on the task-zone luminance (`-t x y angle`) or, without a task,
//! on the average luminance of the picture.
//!
//! Where evalglare 3.06 differs from the 2.02 source this was first read
//! from, the behaviour of 3.06 (what pyradiance ships) is followed, found
//! by comparing outputs: the default threshold is 2000 cd/m2, a source's
//! centroid is weighted by solid angle times luminance, and the background
//! luminance is (Ev - Ev_direct) / pi, and DGP is printed without the
//! low-light correction (see [`GlareOptions::low_light_correction`]).
//!
//! A known difference: below the line of sight (Iwata's formula) evalglare
//! 3.06 prints larger position indices than its 2.02 source gives (5.99
//! and 4.67 against our 2.62 and 2.58 for two small sources of the test
//! image); the formula of 3.06 was not found, so 2.02's is kept. On the
//! test renderings this moves DGP by at most 0.003.
//!
//! Checked against evalglare 3.06 (pyradiance 1.3.1) on its own test
//! image and on renderings of the example office: see the crate's tests.

pub mod annual;
pub mod geometry;
pub mod output;
pub mod sources;

pub use geometry::Geometry;
pub use sources::Source;

use crate::error::{MetricsError, Result};
use crate::hdr::HdrImage;

/// Zones of evalglare's `-l x y angle` / `-L x y angle1 angle2`: zone 1
/// within `inner` of pixel `(x, y)`, zone 2 the ring out to `outer`.
/// Angles are evalglare's search distances: twice the angle between
/// directions, in radians.
#[derive(Clone, Debug, PartialEq)]
pub struct Zones {
    /// Centre pixel, from the left.
    pub x: usize,
    /// Centre pixel, from the bottom.
    pub y: usize,
    /// Zone 1 radius.
    pub inner: f64,
    /// Zone 2 outer radius (`-L`), none with `-l`.
    pub outer: Option<f64>,
}

/// A pixel position given as a number (evalglare's `-t`, `-l`, `-L`): a
/// whole number >= 0, or an error naming the value.
pub fn pixel_position(v: f64) -> Result<usize> {
    if v < 0.0 || v.fract() != 0.0 {
        return Err(MetricsError::parameter(format!(
            "pixel position {v} must be a whole number >= 0"
        )));
    }
    Ok(v as usize)
}

/// Options of an evaluation (evalglare's defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct GlareOptions {
    /// `-b`: above 100 a luminance threshold (cd/m2), else a factor on the
    /// task or average luminance. Default 2000 cd/m2 (evalglare 3).
    pub threshold: f64,
    /// `-r`: the search angle (radians, twice the angle between pixels).
    /// Default 0.2.
    pub search_angle: f64,
    /// `-y` / `-x`: peak extraction on (default) or off.
    pub peak_extraction: bool,
    /// `-Y`: luminance from which pixels are split into peak sources. Default 50000.
    pub peak_limit: f64,
    /// `-t x y angle`: the task zone (centre pixel from the left and the
    /// bottom, radius as a search distance).
    pub task: Option<(usize, usize, f64)>,
    /// `-B angle`: band statistics within `angle` (radians) of the
    /// horizontal midline.
    pub band: Option<f64>,
    /// `-l` / `-L`: zones.
    pub zones: Option<Zones>,
    /// Multiply DGP by the low-light correction when Ev < 1000 lux
    /// (docs/conventions.md, "Glare"; evalglare 1.03 to 2.x). Default on.
    /// evalglare 3.06 (pyradiance 1.3.1) prints DGP without it: turn it off
    /// to compare with that version.
    pub low_light_correction: bool,
}

impl Default for GlareOptions {
    fn default() -> Self {
        GlareOptions {
            threshold: 2000.0,
            search_angle: 0.2,
            peak_extraction: true,
            peak_limit: 50000.0,
            task: None,
            band: None,
            zones: None,
            low_light_correction: true,
        }
    }
}

/// Luminance statistics of a region (evalglare's band and zone lines).
#[derive(Clone, Debug, PartialEq)]
pub struct RegionStats {
    /// Solid angle (sr).
    pub omega: f64,
    /// Solid-angle weighted average luminance.
    pub average: f64,
    /// Median of the pixel luminances.
    pub median: f64,
    /// Standard deviation of the pixel luminances (population).
    pub std_dev: f64,
    /// 75th percentile (evalglare's: the mean of sorted samples
    /// `floor(0.75 n) - 1` and `floor(0.75 n)`).
    pub p75: f64,
    /// 95th percentile (likewise).
    pub p95: f64,
    /// Lowest pixel luminance.
    pub min: f64,
    /// Highest pixel luminance.
    pub max: f64,
}

impl RegionStats {
    /// Statistics of `(luminance, solid angle)` samples; none when empty.
    pub fn of(samples: &[(f64, f64)]) -> Option<RegionStats> {
        if samples.is_empty() {
            return None;
        }
        let n = samples.len();
        let omega: f64 = samples.iter().map(|s| s.1).sum();
        let average = samples.iter().map(|s| s.0 * s.1).sum::<f64>() / omega;
        let mut v: Vec<f64> = samples.iter().map(|s| s.0).collect();
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / n as f64;
        let mean2 = v.iter().map(|x| x * x).sum::<f64>() / n as f64;
        let median = if n.is_multiple_of(2) {
            (v[n / 2] + v[n / 2 - 1]) / 2.0
        } else {
            v[n / 2]
        };
        let pct = |p: f64| {
            let hi = ((n as f64 * p) as usize).min(n - 1);
            let lo = ((n as f64 * p - 1.0).max(0.0) as usize).min(n - 1);
            (v[hi] + v[lo]) / 2.0
        };
        Some(RegionStats {
            omega,
            average,
            median,
            std_dev: (mean2 - mean * mean).max(0.0).sqrt(),
            p75: pct(0.75),
            p95: pct(0.95),
            min: v[0],
            max: v[n - 1],
        })
    }
}

/// A glare source in the result, with its position index.
#[derive(Clone, Debug, PartialEq)]
pub struct GlareSource {
    /// Pixels.
    pub pixels: usize,
    /// Centroid, pixels from the left.
    pub x: f64,
    /// Centroid, pixels from the TOP (as evalglare prints it).
    pub y: f64,
    /// Average luminance (cd/m2).
    pub luminance: f64,
    /// Solid angle (sr).
    pub omega: f64,
    /// Guth position index.
    pub position_index: f64,
    /// Direct vertical illuminance from the source (lux).
    pub e_glare: f64,
    /// 0, or the zone (1, 2) this piece was split into.
    pub zone: u8,
}

/// The result of one evaluation (evalglare's `-d` values).
#[derive(Clone, Debug, PartialEq)]
pub struct GlareResult {
    /// Daylight glare probability, with the low-light correction.
    pub dgp: f64,
    /// Solid-angle weighted average luminance of the picture (cd/m2).
    pub average_luminance: f64,
    /// Vertical eye illuminance (lux).
    pub ev: f64,
    /// Background luminance: (Ev - Ev direct) / pi, as evalglare 3 (cd/m2).
    pub background_luminance: f64,
    /// Direct vertical illuminance from the sources (lux).
    pub ev_direct: f64,
    /// Daylight glare index (0 without sources).
    pub dgi: f64,
    /// Unified glare rating (0 without sources).
    pub ugr: f64,
    /// Average luminance of all sources (cd/m2).
    pub source_luminance: f64,
    /// Solid angle of all sources (sr).
    pub source_omega: f64,
    /// The threshold used (cd/m2).
    pub threshold: f64,
    /// Total evaluated solid angle (sr).
    pub omega: f64,
    /// Sources with pixels, in evalglare's order.
    pub sources: Vec<GlareSource>,
    /// Band statistics, with `-B`.
    pub band: Option<RegionStats>,
    /// Zone 1 statistics, with zones.
    pub zone1: Option<RegionStats>,
    /// Zone 2 statistics, with `-L`.
    pub zone2: Option<RegionStats>,
}

/// DGP from Ev and the sources' `(L, omega, P)`, with the low-light
/// correction (docs/conventions.md, "Glare"; evalglare's `get_dgp`).
pub fn dgp(ev: f64, sources: impl IntoIterator<Item = (f64, f64, f64)>) -> f64 {
    low_light_correction(ev) * dgp_uncorrected(ev, sources)
}

/// The low-light factor exp(0.024 Ev - 4) / (1 + exp(0.024 Ev - 4)) below
/// 1000 lux, else 1.
pub fn low_light_correction(ev: f64) -> f64 {
    if ev < 1000.0 {
        let a = (0.024 * ev - 4.0).exp();
        a / (1.0 + a)
    } else {
        1.0
    }
}

/// DGP without the low-light correction, capped at 1 (what evalglare 3.06 prints).
pub fn dgp_uncorrected(ev: f64, sources: impl IntoIterator<Item = (f64, f64, f64)>) -> f64 {
    let sum: f64 = sources
        .into_iter()
        .map(|(l, om, p)| l * l / (p * p) * om)
        .sum();
    let d = if ev > 0.0 {
        5.87e-5 * ev + 0.159 + 0.092 * (1.0 + sum / ev.powf(1.87)).log10()
    } else {
        0.159
    };
    d.min(1.0)
}

/// Evaluates a picture of `lum` (cd/m2 per pixel, top scanline first, as
/// stored in an [`HdrImage`] or a row of a view product) with geometry `g`.
pub fn evaluate(g: &Geometry, lum_picture: &[f64], opts: &GlareOptions) -> Result<GlareResult> {
    let n = g.width * g.height;
    if lum_picture.len() != n {
        return Err(MetricsError::dimensions(format!(
            "{} luminances for a {} x {} picture",
            lum_picture.len(),
            g.width,
            g.height
        )));
    }
    // evalglare's pixel order: y from the bottom; pixels it does not
    // evaluate are black.
    let mut lum = vec![0.0; n];
    for y in 0..g.height {
        for x in 0..g.width {
            let i = g.index(x, y);
            if g.valid[i] {
                let l = lum_picture[g.picture_index(x, y)];
                lum[i] = if l.is_finite() { l } else { 0.0 };
            }
        }
    }
    let (mut sang, mut ev, mut avlum) = (0.0, 0.0, 0.0);
    for x in 0..g.width {
        for y in 0..g.height {
            let i = g.index(x, y);
            if g.valid[i] {
                let om = g.omega[i];
                sang += om;
                ev += g.cos[i] * om * lum[i];
                avlum += om * lum[i];
            }
        }
    }
    if sang <= 0.0 {
        return Err(MetricsError::view(
            "no pixel of the picture lies in the view (zero solid angle)",
        ));
    }
    avlum /= sang;
    let mut task_lum = avlum;
    if let Some((tx, ty, angle)) = opts.task {
        if tx >= g.width || ty >= g.height {
            return Err(MetricsError::parameter(format!(
                "task position {tx} {ty} outside the {} x {} picture",
                g.width, g.height
            )));
        }
        let c = g.index(tx, ty);
        let (mut s, mut o) = (0.0, 0.0);
        for (i, l) in lum.iter().enumerate() {
            if g.angle(c, i) * 2.0 <= angle {
                s += g.omega[i] * l;
                o += g.omega[i];
            }
        }
        if o > 0.0 {
            task_lum = s / o;
        }
    }
    let threshold = if opts.threshold > 100.0 {
        opts.threshold
    } else {
        opts.threshold * task_lum
    };
    // evalglare's check of the search radius in pixels at the centre.
    let (rmx, rmy) = (g.width / 2, g.height / 2);
    let (rx, ry) = (
        (g.width / 2 + 10).min(g.width - 1),
        (g.height / 2 + 10).min(g.height - 1),
    );
    let r_center = g.angle(g.index(rmx, rmy), g.index(rx, ry)) * 2.0 / 10.0;
    let search_pix = if r_center > 0.0 {
        opts.search_angle / r_center
    } else {
        f64::INFINITY
    };
    let r = opts.search_angle as f32 as f64;
    let mut map = sources::SourceMap::new(g, &lum);
    let lum_total_max = map.detect(threshold, r, search_pix > 1.0);
    if opts.peak_extraction && search_pix >= 1.0 && lum_total_max > opts.peak_limit {
        map.extract_peaks(opts.peak_limit, r);
    }
    let ev_direct = map.direct_illuminance();
    let band = opts.band.and_then(|angle| {
        let y_mid = (g.height - 1) / 2;
        let mut s = Vec::new();
        for x in 0..g.width {
            for y in 0..g.height {
                let i = g.index(x, y);
                if g.valid[i] && (g.angle(g.index(x, y_mid), i) <= angle || y == y_mid) {
                    s.push((lum[i], g.omega[i]));
                }
            }
        }
        RegionStats::of(&s)
    });
    let (mut zone1, mut zone2) = (None, None);
    if let Some(z) = &opts.zones {
        if z.x >= g.width || z.y >= g.height {
            return Err(MetricsError::parameter(format!(
                "zone centre {} {} outside the {} x {} picture",
                z.x, z.y, g.width, g.height
            )));
        }
        let samples = map.split_zones(z);
        zone1 = RegionStats::of(&samples.z1);
        zone2 = RegionStats::of(&samples.z2);
    }
    let live: Vec<&Source> = map.sources.iter().filter(|s| s.pixels > 0.0).collect();
    let (mut lsum, mut osum) = (0.0, 0.0);
    for s in &live {
        lsum += s.luminance * s.omega;
        osum += s.omega;
    }
    // evalglare 3: the background is the indirect part of Ev over pi.
    let background = (ev - ev_direct) / std::f64::consts::PI;
    let source_luminance = if live.is_empty() { 0.0 } else { lsum / osum };
    let out: Vec<GlareSource> = live
        .iter()
        .map(|s| GlareSource {
            pixels: s.pixels as usize,
            x: s.x,
            y: g.height as f64 - s.y,
            luminance: s.luminance,
            omega: s.omega,
            position_index: g.position_index(s.x, s.y),
            e_glare: s.e_glare,
            zone: if s.z1 < 0 { (-s.z1) as u8 } else { 0 },
        })
        .collect();
    let mut d = dgp_uncorrected(
        ev,
        out.iter().map(|s| (s.luminance, s.omega, s.position_index)),
    );
    if opts.low_light_correction {
        d *= low_light_correction(ev);
    }
    let (mut ugr, mut dgi) = (0.0, 0.0);
    if !out.is_empty() {
        let sum: f64 = out
            .iter()
            .map(|s| (s.luminance / s.position_index).powi(2) * s.omega)
            .sum();
        ugr = if background <= 0.0 {
            -99.0
        } else {
            8.0 * (0.25 / background * sum).log10()
        };
        let dsum: f64 = out
            .iter()
            .map(|s| {
                let om = s.omega / s.position_index / s.position_index;
                0.478 * s.luminance.powf(1.6) * om.powf(0.8)
                    / (background + 0.07 * s.omega.sqrt() * s.luminance)
            })
            .sum();
        dgi = 10.0 * dsum.log10();
    }
    Ok(GlareResult {
        dgp: d,
        average_luminance: avlum,
        ev,
        background_luminance: background,
        ev_direct,
        dgi,
        ugr,
        source_luminance,
        source_omega: osum,
        threshold,
        omega: sang,
        sources: out,
        band,
        zone1,
        zone2,
    })
}

/// Evaluates a picture read from a file, with the view from its header
/// (or `view`, which overrides it, as evalglare's command-line view does).
pub fn evaluate_image(
    img: &HdrImage,
    view: Option<&daylight_scene::view::View>,
    opts: &GlareOptions,
) -> Result<GlareResult> {
    let v = view.or(img.view.as_ref()).ok_or_else(|| {
        MetricsError::view("the picture has no VIEW= line in its header and no view was given")
    })?;
    let g = Geometry::new(v, img.width, img.height)?;
    evaluate(&g, &img.luminances(), opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_scene::view::View;

    #[test]
    fn dgp_formula_and_low_light_correction_by_hand() {
        // No sources, Ev = 2000: 5.87e-5 * 2000 + 0.159.
        assert!((dgp(2000.0, []) - (0.1174 + 0.159)).abs() < 1e-12);
        // One source L = 5000, omega = 0.01, P = 2 at Ev = 3000.
        let by_hand = 5.87e-5 * 3000.0
            + 0.092 * (1.0f64 + 5000.0 * 5000.0 * 0.01 / 4.0 / 3000f64.powf(1.87)).log10()
            + 0.159;
        assert!((dgp(3000.0, [(5000.0, 0.01, 2.0)]) - by_hand).abs() < 1e-12);
        // Ev = 500: times exp(8)/(1+exp(8)).
        let c = 8f64.exp() / (1.0 + 8f64.exp());
        assert!((dgp(500.0, []) - c * (5.87e-5 * 500.0 + 0.159)).abs() < 1e-12);
        assert!(dgp(1e9, []) <= 1.0);
    }

    #[test]
    fn uniform_sky_with_one_bright_patch() {
        // Uniform 100 cd/m2 hemisphere: Ev = pi 100, no source at -b 2000;
        // a 3000 cd/m2 disk straight ahead is one source, centred.
        let v = View::from_args("-vta -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180").unwrap();
        let g = Geometry::new(&v, 64, 64).unwrap();
        let mut lum = vec![100.0; 64 * 64];
        let r = evaluate(
            &g,
            &lum,
            &GlareOptions {
                threshold: 2000.0,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(
            (r.ev - std::f64::consts::PI * 100.0).abs() < 1.0,
            "{}",
            r.ev
        );
        assert!(r.sources.is_empty());
        for row in 28..36 {
            for x in 28..36 {
                lum[row * 64 + x] = 3000.0;
            }
        }
        let r = evaluate(
            &g,
            &lum,
            &GlareOptions {
                threshold: 2000.0,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(r.sources.len(), 1);
        let s = &r.sources[0];
        assert_eq!(s.pixels, 64);
        assert!(
            (s.x - 31.5).abs() < 0.01 && (s.y - 32.5).abs() < 0.01,
            "{s:?}"
        );
        assert!((s.luminance - 3000.0).abs() < 1e-6);
        assert!(s.position_index < 1.1);
        // Background: the indirect part of Ev over pi, close to the 100 cd/m2
        // of the rest of the field (the rim pixels evalglare drops lose a bit).
        let lb = (r.ev - r.ev_direct) / std::f64::consts::PI;
        assert!((r.background_luminance - lb).abs() < 1e-9);
        assert!((lb - 100.0).abs() < 6.0, "{lb}");
        let by_hand = dgp(r.ev, [(3000.0, s.omega, s.position_index)]);
        assert!((r.dgp - by_hand).abs() < 1e-12);
        // Wrong size is an error naming both.
        let e = evaluate(&g, &lum[..10], &GlareOptions::default()).unwrap_err();
        assert!(e.to_string().contains("64 x 64"), "{e}");
    }

    #[test]
    fn region_stats_by_hand() {
        let s = RegionStats::of(&[(1.0, 1.0), (2.0, 1.0), (3.0, 2.0), (4.0, 0.0)]).unwrap();
        assert_eq!(s.median, 2.5);
        assert_eq!((s.min, s.max), (1.0, 4.0));
        assert!((s.average - 9.0 / 4.0).abs() < 1e-12);
        // n = 4: 75th = mean of v[2], v[3]; 95th = mean of v[2], v[3].
        assert_eq!(s.p75, 3.5);
        assert_eq!(s.p95, 3.5);
        assert!((s.std_dev - 1.25f64.sqrt()).abs() < 1e-12);
        assert!(RegionStats::of(&[]).is_none());
    }
}
