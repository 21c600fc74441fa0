//! Sky matrices: one column per time step, one row per patch (row 0 the
//! ground), RGB "visible radiance" in W sr-1 m-2 (luminance / 179), as
//! Radiance's gendaymtx makes them.
//!
//! The computation follows gendaymtx 6.0a step by step, including where it
//! stores intermediate values as `f32` (the patch arrays, the per-patch
//! luminances, the sun's added radiance), so the printed `%.3g` digits
//! match. Time steps are independent and computed in parallel; only the
//! EPW dew-point history (a 3-hour running mean) and the leap-day offset
//! carry from one step to the next, and those are resolved first, in order.
//!
//! The kinds of matrix ([`SkyOptions`]): full sky (sun spread over the 4
//! nearest patches), sky only (`-s`), sun only (`-d`), the five-phase sun
//! matrix (`-5 0.533`: one nearest patch, divided by the solar disk's solid
//! angle), sun-up hours only (`-u`), rotation, ground and sky colours,
//! visible or solar radiance. [`sun_compact`] gives the five-phase sun
//! matrix as a list of (patch, RGB) per hour instead of a dense matrix.

use std::f64::consts::PI;

use daylight_matrix::Matrix;
use rayon::prelude::*;

use crate::error::SkyError;
use crate::patches::ReinhartSky;
use crate::perez;
use crate::solar::{self, SolarModel, Trig};
use crate::weather::{DirectKind, Weather, WeatherFormat};

/// What the matrix holds: Radiance's visible radiance or solar radiance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quantity {
    /// Visible radiance (luminance / 179), gendaymtx `-O0`.
    #[default]
    Visible,
    /// Solar radiance (W sr-1 m-2 of the full spectrum), gendaymtx `-O1`.
    Solar,
}

/// Options of a sky matrix, with gendaymtx's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyOptions {
    /// Reinhart subdivision MF:n (`-m`), 1 = Tregenza.
    pub subdivision: usize,
    /// Site rotation in degrees (`-r`): the sky turns by minus this angle.
    pub rotation_deg: f64,
    /// Ground reflectance RGB (`-g`); 0.2 each by default.
    pub ground_reflectance: [f32; 3],
    /// Sky colour RGB (`-c`); `.96 1.004 1.118` by default. All zero: no sky.
    pub sky_color: [f32; 3],
    /// Sun colour RGB; all zero: no sun (`-s`).
    pub sun_color: [f32; 3],
    /// Number of nearest patches the sun is spread over (4; 1 with `-5`).
    pub sun_patches: usize,
    /// Fixed solid angle (sr) the sun's radiance is divided by instead of the
    /// patch's (`-5 DIAMETER_DEG`), or `None`.
    pub sun_solid_angle: Option<f64>,
    /// Keep only time steps with the sun above -0.2665 degrees (`-u`).
    pub sun_hours_only: bool,
    /// Visible or solar radiance (`-O0` / `-O1`).
    pub quantity: Quantity,
    /// Evaluate the sine of patch altitudes in the sky's normalisation with
    /// Radiance's 1024-entry table (`tsin`), as the older gendaymtx that made
    /// `test/gen/ref/test.smx` did; today's build uses exact `sin`.
    pub sine_table: bool,
    /// Solar position algorithm (Radiance's reproduces gendaymtx).
    pub solar_model: SolarModel,
}

impl Default for SkyOptions {
    fn default() -> Self {
        SkyOptions {
            subdivision: 1,
            rotation_deg: 0.,
            ground_reflectance: [0.2; 3],
            sky_color: [0.96, 1.004, 1.118],
            sun_color: [1.; 3],
            sun_patches: 4,
            sun_solid_angle: None,
            sun_hours_only: false,
            quantity: Quantity::Visible,
            sine_table: false,
            solar_model: SolarModel::Radiance,
        }
    }
}

impl SkyOptions {
    /// Sky without the sun (gendaymtx `-s`).
    pub fn sky_only(mut self) -> Self {
        self.sun_color = [0.; 3];
        self
    }

    /// The sun alone, no sky and no ground (gendaymtx `-d`).
    pub fn sun_only(mut self) -> Self {
        self.sky_color = [0.; 3];
        self.ground_reflectance = [0.; 3];
        self
    }

    /// Five-phase sun: one nearest patch, radiance over a disk of
    /// `diameter_deg` (gendaymtx `-5 0.533`).
    pub fn five_phase(mut self, diameter_deg: f64) -> Result<Self, SkyError> {
        let r = PI / 360. * diameter_deg;
        if r.is_nan() || r <= 0. {
            return Err(SkyError::option(format!(
                "solar disk diameter must be positive, got {diameter_deg}"
            )));
        }
        self.sun_patches = 1;
        self.sun_solid_angle = Some(r * r * PI);
        Ok(self)
    }
}

fn bright(c: [f32; 3]) -> f64 {
    0.265 * c[0] as f64 + 0.670 * c[1] as f64 + 0.065 * c[2] as f64
}

/// A sky matrix: rows = patches (row 0 the ground), columns = the time
/// steps kept, RGB; plus which weather record each column is.
#[derive(Clone, Debug)]
pub struct SkyMatrix {
    /// The values, in Radiance's orientation (patches x steps x 3).
    matrix: Matrix,
    /// For each column, the index of its record in the weather data.
    pub records: Vec<usize>,
    /// Latitude (degrees north) and longitude (degrees east) for `LATLONG=`.
    pub latlong: (f64, f64),
}

impl SkyMatrix {
    /// Number of rows: patches including the ground.
    pub fn patches(&self) -> usize {
        self.matrix.rows()
    }

    /// Number of columns (time steps kept).
    pub fn steps(&self) -> usize {
        self.records.len()
    }

    /// All values, row-major: `data[(patch * steps + step) * 3 + k]`.
    pub fn data(&self) -> &[f32] {
        self.matrix.data()
    }

    /// RGB of patch `p` at column `s`.
    pub fn value(&self, p: usize, s: usize) -> [f32; 3] {
        let e = self.matrix.element(p, s);
        [e[0], e[1], e[2]]
    }

    /// Column `s` (all patches, RGB adjacent), copied.
    pub fn column(&self, s: usize) -> Vec<f32> {
        (0..self.patches()).flat_map(|p| self.value(p, s)).collect()
    }

    /// The matrix (patches x steps, 3 components).
    pub fn matrix(&self) -> &Matrix {
        &self.matrix
    }

    /// The matrix, consuming this.
    pub fn into_matrix(self) -> Matrix {
        self.matrix
    }
}

/// Per-step inputs resolved in file order (dew point history, leap day).
struct StepInput {
    record: usize,
    jd: i32,
    hour: f64,
    dew_point: f64,
    direct: f64,
    diffuse: f64,
    altitude: f64,
    azimuth: f64,
}

fn step_inputs(w: &Weather, o: &SkyOptions) -> Vec<StepInput> {
    let site = w.location.site();
    let mut out = Vec::with_capacity(w.records.len());
    let mut dew_point = 11.0f64;
    let mut hist = [-100f32; 2];
    let mut leap_day = 0;
    let epw_like = w.format != WeatherFormat::Wea;
    for (idx, r) in w.records.iter().enumerate() {
        if epw_like {
            match r.dew_point {
                Some(dp) => {
                    let dp = dp as f32;
                    if hist[0] < -99. {
                        hist = [dp, dp];
                    }
                    dew_point = (1. / 3.) * (hist[0] + hist[1] + dp) as f64;
                    hist = [hist[1], dp];
                }
                None => hist[0] = -100.,
            }
        }
        let jd = if r.month == 2 && r.day == 29 {
            leap_day = 1;
            60
        } else {
            solar::jdate(r.month, r.day) + leap_day
        };
        let (altitude, azimuth) = match o.solar_model {
            SolarModel::Radiance => {
                let sd = solar::sdec(jd);
                let st = r.hour + solar::stadj(&site, jd);
                (solar::salt(&site, sd, st), solar::sazi(&site, sd, st) + PI)
            }
            SolarModel::Michalsky => {
                let p = solar::michalsky_position(
                    &site,
                    r.year.unwrap_or(2001),
                    r.month,
                    r.day,
                    r.hour,
                );
                (p.altitude, p.azimuth)
            }
        };
        let sun_in_sky = altitude > -(0.533f64 / 2.) * (PI / 180.);
        if o.sun_hours_only && !sun_in_sky {
            continue;
        }
        let azimuth = azimuth - o.rotation_deg * (PI / 180.);
        // Negative irradiance (flagged by the reader) would give negative radiance.
        let (mut direct, diffuse) = (r.direct.max(0.), r.diffuse.max(0.));
        if w.direct_kind == DirectKind::Horizontal && direct + diffuse > 1e-4 && altitude > 1e-6 {
            direct /= altitude.sin();
        }
        out.push(StepInput {
            record: idx,
            jd,
            hour: r.hour,
            dew_point,
            direct,
            diffuse,
            altitude,
            azimuth,
        });
    }
    out
}

/// Patch data shared by all steps.
struct Layout {
    sky: ReinhartSky,
    /// Unit vectors to patch centres (as gendaymtx's `rh_vector`).
    vec: Vec<[f64; 3]>,
    /// `rh_cos(i) * rh_dom[i]` as gendaymtx multiplies them.
    cos: Vec<f64>,
    /// cos and sin of each patch's zenith angle, and the zenith angle.
    zsa: Vec<(f64, f64, f64)>,
    /// cos and sin of each patch's azimuth (for the fast path of the luminance).
    azcs: Vec<(f64, f64)>,
}

impl Layout {
    fn new(n: usize, sine_table: bool) -> Result<Self, SkyError> {
        let sky = ReinhartSky::new(n)?;
        let trig = if sine_table {
            Trig::table()
        } else {
            Trig::exact()
        };
        let mut vec = Vec::with_capacity(sky.len());
        let mut cos = Vec::with_capacity(sky.len());
        let mut zsa = Vec::with_capacity(sky.len());
        let mut azcs = Vec::with_capacity(sky.len());
        for p in 0..sky.len() {
            let (a, z) = (sky.altitude(p) as f64, sky.azimuth(p) as f64);
            vec.push(direction(&Trig::exact(), a, z));
            // only `rh_cos` (the normalising sine) went through the table in
            // the build that made test.smx; checked token for token
            cos.push(trig.sin(a));
            let zeta = PI * 0.5 - a;
            zsa.push((zeta.cos(), zeta.sin(), zeta));
            azcs.push((z.cos(), z.sin()));
        }
        Ok(Layout {
            sky,
            vec,
            cos,
            zsa,
            azcs,
        })
    }
}

/// gendaymtx's `vector(v, alt, azi)`.
fn direction(t: &Trig, alt: f64, azi: f64) -> [f64; 3] {
    let c = t.cos(alt);
    [c * t.sin(azi), c * t.cos(azi), t.sin(alt)]
}

/// What one step put where the sun is (for the compact sun form).
#[derive(Clone, Copy, Debug, Default)]
struct SunHit {
    patch: usize,
    rgb: [f32; 3],
}

/// The nearest patch, and the range of all patches the sun went to.
#[derive(Clone, Copy, Debug)]
struct SunPatches {
    hit: SunHit,
    lo: usize,
    hi: usize,
}

/// Fills `parr` (all zero on entry) for one step; returns the patch range
/// outside which it stays zero, and the nearest sun patch.
fn compute_step(
    l: &Layout,
    o: &SkyOptions,
    s: &StepInput,
    parr: &mut [f32],
) -> (std::ops::Range<usize>, Option<SunHit>) {
    let np = l.sky.len();
    if s.direct + s.diffuse <= 1e-4 {
        return (0..0, None);
    }
    let c = perez::condition(
        s.altitude,
        s.jd,
        s.dew_point,
        s.direct,
        s.diffuse,
        o.quantity == Quantity::Solar,
    );
    let (diff_illum, dir_illum) = (c.diffuse_illuminance, c.direct_illuminance);
    // ground
    let mut g = diff_illum as f32;
    if s.altitude > 0. {
        g = (g as f64 + dir_illum * s.altitude.sin()) as f32;
    }
    g = (g as f64 * (1. / PI / perez::WHITE_EFFICACY)) as f32;
    for (v, r) in parr[..3].iter_mut().zip(o.ground_reflectance) {
        *v = g * r;
    }
    let sky_on = bright(o.sky_color) > 1e-4;
    if sky_on {
        let p = perez::parameters(&c);
        let (csz, ssz) = (c.zenith.cos(), c.zenith.sin());
        let sun_cs = (s.azimuth.cos(), s.azimuth.sin());
        let azi = l.sky.azimuths();
        let dom = l.sky.solid_angles();
        let mut norm = 0.0f64;
        // Everything but the azimuth difference is constant along a band; the
        // products are formed exactly as gendaymtx forms them, and the sum
        // runs in patch order, so the result is the same to the last bit.
        for b in 0..l.sky.band_count() {
            let band = l.sky.band(b);
            let (cz, sz_, zeta) = l.zsa[band.start];
            let grad = 1.0 + p[0] * (p[1] / zeta.cos()).exp();
            let (c0, s0) = (csz * cz, ssz * sz_);
            let cw = l.cos[band.start];
            let dw = dom[band.start] as f64;
            for (i, &az) in band.clone().zip(&azi[band.clone()]) {
                let v = match fast_luminance(&p, grad, c0, s0, l.azcs[i], sun_cs) {
                    Some(v) => v,
                    None => {
                        let aas = (az as f64 - s.azimuth).abs();
                        let sspa = (c0 + s0 * aas.cos()).clamp(-1., 1.).acos();
                        let cg = sspa.cos();
                        let lum = grad * (1.0 + p[2] * (p[3] * sspa).exp() + p[4] * cg * cg);
                        if lum < 0. || lum.is_nan() {
                            0.
                        } else {
                            lum as f32
                        }
                    }
                };
                parr[3 * i] = v;
                norm += v as f64 * cw * dw;
            }
        }
        let uniform = norm <= 1e-6;
        if uniform {
            norm = PI;
        }
        let scale = diff_illum / norm * (1. / perez::WHITE_EFFICACY);
        for i in 1..np {
            let v = if uniform { 1.0f32 } else { parr[3 * i] };
            let v = (v as f64 * scale) as f32;
            for k in 0..3 {
                parr[3 * i + k] = v * o.sky_color[k];
            }
        }
    }
    let sun = add_direct(l, o, s, dir_illum, parr);
    let range = if sky_on {
        0..np
    } else {
        let ground = o.ground_reflectance.iter().any(|&r| r != 0.);
        let lo = if ground { 0 } else { sun.map_or(np, |h| h.lo) };
        let hi = sun.map_or(if ground { 1 } else { 0 }, |h| h.hi + 1);
        lo.min(hi)..hi
    };
    (range, sun.map(|h| h.hit))
}

/// The patch luminance gendaymtx stores (`f32`), computed with two libm
/// calls instead of four, or `None` where that cannot be proven equal.
///
/// gendaymtx evaluates `cos(|azi - A|)` and `cos(acos(x))`; here the first
/// comes from precomputed cosines and sines of both angles and the second is
/// `x` itself. Both differ from gendaymtx's values by a few units of 1e-16;
/// `bound` carries that error (with a safety factor of 16) through `acos`,
/// `exp` and the Perez formula. When the whole interval `lum +- bound` rounds
/// to one `f32`, that `f32` is gendaymtx's result, whatever its own rounding
/// errors; otherwise (3 patches in 518 800 in the test below, and always
/// within 0.01 degree of the sun or its antipode) the caller takes the exact
/// path. The matrices stay bit-identical to gendaymtx's.
#[inline]
fn fast_luminance(
    p: &[f64; 5],
    grad: f64,
    c0: f64,
    s0: f64,
    (caz, saz): (f64, f64),
    (ca, sa): (f64, f64),
) -> Option<f32> {
    const DX: f64 = 4e-15; // bound on |x - gendaymtx's x| and |x - cos(acos(x))|
    let x = (c0 + s0 * (caz * ca + saz * sa)).clamp(-1., 1.);
    let one_m = 1. - x * x;
    if one_m <= 1e-8 {
        return None;
    }
    let sspa = x.acos();
    let ex = (p[3] * sspa).exp();
    let lum = grad * (1.0 + p[2] * ex + p[4] * x * x);
    let ds = DX / one_m.sqrt() + 5e-16 * sspa;
    let rel_ex = p[3].abs() * ds + 5e-16 * (1. + (p[3] * sspa).abs());
    let bound = grad.abs()
        * ((p[2] * ex).abs() * rel_ex
            + p[4].abs() * 3. * DX
            + 5e-16 * (1. + (p[2] * ex).abs() + p[4].abs()))
        + 5e-16 * lum.abs();
    let bound = 16. * bound;
    let (lo, hi) = (lum - bound, lum + bound);
    if lo > 0. && (lo as f32) == (hi as f32) {
        Some(lum as f32)
    } else if hi < 0. {
        Some(0.)
    } else {
        None
    }
}

fn add_direct(
    l: &Layout,
    o: &SkyOptions,
    s: &StepInput,
    dir_illum: f64,
    parr: &mut [f32],
) -> Option<SunPatches> {
    if dir_illum <= 1e-4 || bright(o.sun_color) <= 1e-4 {
        return None;
    }
    let nsuns = o.sun_patches.clamp(1, 4);
    let mut near = [(-1.0f64, 0usize); 4];
    let sv = direction(&Trig::exact(), s.altitude, s.azimuth);
    for (p, pv) in l.vec.iter().enumerate().skip(1) {
        let d = pv[0] * sv[0] + pv[1] * sv[1] + pv[2] * sv[2];
        for i in 0..nsuns {
            if d > near[i].0 {
                for j in (i + 1..nsuns).rev() {
                    near[j] = near[j - 1];
                }
                near[i] = (d, p);
                break;
            }
        }
    }
    let mut wta = [0.0f64; 4];
    let mut wtot = 0.0;
    for i in (0..nsuns).rev() {
        wta[i] = 1. / (1.002 - near[i].0);
        wtot += wta[i];
    }
    let mut hit = SunHit::default();
    let (mut lo, mut hi) = (usize::MAX, 0);
    for i in (0..nsuns).rev() {
        let p = near[i].1;
        (lo, hi) = (lo.min(p), hi.max(p));
        let mut val = (wta[i] * dir_illum / (perez::WHITE_EFFICACY * wtot)) as f32;
        let sa = o.sun_solid_angle.unwrap_or(l.sky.solid_angle(p) as f64);
        val = (val as f64 / sa) as f32;
        let mut rgb = [0f32; 3];
        for k in 0..3 {
            rgb[k] = val * o.sun_color[k];
            parr[3 * p + k] += rgb[k];
        }
        if i == 0 {
            hit = SunHit { patch: p, rgb };
        }
    }
    Some(SunPatches { hit, lo, hi })
}

/// Computes the sky matrix of `weather` with `opts`.
///
/// Steps are computed in parallel in tiles of [`TILE`] consecutive steps;
/// each tile is transposed while it is in cache and copied into the
/// patch-major matrix, so no pass over the whole matrix is strided.
pub fn sky_matrix(weather: &Weather, opts: &SkyOptions) -> Result<SkyMatrix, SkyError> {
    sky_matrix_within(weather, opts, u64::MAX)
}

/// As [`sky_matrix`], refusing ([`ErrorKind::TooLarge`](crate::ErrorKind))
/// a matrix larger than `limit_bytes` before allocating it: MF:100 over a
/// year is 1.46 million patches by 8760 hours, 153 GB.
pub fn sky_matrix_within(
    weather: &Weather,
    opts: &SkyOptions,
    limit_bytes: u64,
) -> Result<SkyMatrix, SkyError> {
    // The layout and the time steps are made once: checked here, then
    // computed from.
    let layout = Layout::new(opts.subdivision, opts.sine_table)?;
    let steps = step_inputs(weather, opts);
    let (patches, nsteps) = (layout.sky.len(), steps.len());
    // f32 RGB; saturating, so that a product too large for u64 is refused.
    let bytes = (patches as u64)
        .saturating_mul(nsteps as u64)
        .saturating_mul(12);
    if bytes > limit_bytes {
        const GIB: f64 = (1u64 << 30) as f64;
        return Err(SkyError::new(crate::ErrorKind::TooLarge {
            patches,
            steps: nsteps,
            gib: bytes as f64 / GIB,
            limit_gib: limit_bytes as f64 / GIB,
        }));
    }
    let (np, ns) = (patches, nsteps);
    let mut matrix = Matrix::zeros(np, ns, 3);
    let tiles: Vec<&[StepInput]> = steps.chunks(TILE).collect();
    // few, large groups: each group ends in a barrier, costly on a busy machine
    let group = 32 * rayon::current_num_threads().max(1);
    // tile buffers, patch-major (tile[(p * len + t) * 3 + k]), reused across
    // groups: fresh allocations of this size cost a page fault per 4 KiB
    let mut bufs: Vec<(Vec<f32>, bool)> = vec![(vec![0f32; np * TILE * 3], false); group];
    for (g, tiles) in tiles.chunks(group).enumerate() {
        let first = g * group * TILE;
        bufs.par_iter_mut().zip(tiles.par_iter()).for_each_init(
            || vec![0f32; np * 3],
            |col, ((buf, used), tile)| {
                if *used {
                    buf.fill(0.);
                }
                *used = false;
                let len = tile.len();
                for (t, s) in tile.iter().enumerate() {
                    let (range, _) = compute_step(&layout, opts, s, col);
                    if range.is_empty() {
                        continue;
                    }
                    *used = true;
                    for p in range.clone() {
                        let j = (p * len + t) * 3;
                        buf[j..j + 3].copy_from_slice(&col[p * 3..p * 3 + 3]);
                    }
                    col[range.start * 3..range.end * 3].fill(0.);
                }
            },
        );
        // copy the tiles into their columns, rows in parallel
        matrix
            .data_mut()
            .par_chunks_mut(ns * 3)
            .enumerate()
            .for_each(|(p, row)| {
                for (i, (tile, (buf, used))) in tiles.iter().zip(&bufs).enumerate() {
                    if *used {
                        let c0 = (first + i * TILE) * 3;
                        let n = tile.len() * 3;
                        row[c0..c0 + n].copy_from_slice(&buf[p * n..(p + 1) * n]);
                    }
                }
            });
    }
    let lat = weather.location.latitude * (PI / 180.) * (180. / PI);
    let lon = -(weather.location.longitude_west * (PI / 180.) * (180. / PI));
    Ok(SkyMatrix {
        matrix,
        records: steps.iter().map(|s| s.record).collect(),
        latlong: (lat, lon),
    })
}

/// Time steps per tile of [`sky_matrix`].
pub const TILE: usize = 16;

/// One hour of the compact sun-only matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunEntry {
    /// Index of the weather record.
    pub record: usize,
    /// Mid-interval hour (local standard time) of that record.
    pub hour: f64,
    /// The patch holding the sun (1-based sky patch index; 0 never occurs).
    pub patch: usize,
    /// The sun's radiance in that patch (RGB).
    pub rgb: [f32; 3],
}

/// The sun-only matrix in compact form: for each time step with a sun, the
/// single nearest patch and its RGB radiance. With `opts.sun_patches == 1`
/// (as [`SkyOptions::five_phase`] sets) it holds exactly the non-zero
/// elements of the dense sun-only matrix; the sky and ground are not
/// computed. Steps without sun are absent; `steps` of the dense matrix is
/// the number of time steps kept (see [`SkyOptions::sun_hours_only`]).
pub fn sun_compact(weather: &Weather, opts: &SkyOptions) -> Result<Vec<SunEntry>, SkyError> {
    if opts.sun_patches != 1 {
        return Err(SkyError::option(
            "the compact sun form needs one sun patch (five-phase options)",
        ));
    }
    let o = opts.clone().sun_only();
    let layout = Layout::new(o.subdivision, o.sine_table)?;
    let steps = step_inputs(weather, &o);
    let np = layout.sky.len();
    let out: Vec<Option<SunEntry>> = steps
        .par_iter()
        .map_init(
            || vec![0f32; np * 3],
            |parr, s| {
                if s.direct + s.diffuse <= 1e-4 {
                    return None;
                }
                let c = perez::condition(
                    s.altitude,
                    s.jd,
                    s.dew_point,
                    s.direct,
                    s.diffuse,
                    o.quantity == Quantity::Solar,
                );
                let h = add_direct(&layout, &o, s, c.direct_illuminance, parr)?.hit;
                parr[3 * h.patch..3 * h.patch + 3].fill(0.);
                Some(SunEntry {
                    record: s.record,
                    hour: s.hour,
                    patch: h.patch,
                    rgb: h.rgb,
                })
            },
        )
        .collect();
    Ok(out.into_iter().flatten().collect())
}

/// The column index of each compact entry in the dense matrix made with
/// the same options (useful to expand the compact form).
pub fn step_records(weather: &Weather, opts: &SkyOptions) -> Vec<usize> {
    step_inputs(weather, opts)
        .iter()
        .map(|s| s.record)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast luminance equals gendaymtx's four-call formula whenever it
    /// answers, and answers for nearly every patch.
    #[test]
    fn fast_luminance_is_exact_when_it_answers() {
        let sky = ReinhartSky::new(3).unwrap();
        let (mut answered, mut total) = (0usize, 0usize);
        let mut seed: u64 = 7;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..400 {
            let alt = rnd() * 1.6 - 0.05;
            let c = perez::condition(
                alt,
                1 + (rnd() * 364.) as i32,
                11.,
                rnd() * 900.,
                1. + rnd() * 400.,
                false,
            );
            let p = perez::parameters(&c);
            let azimuth = rnd() * 7. - 0.3;
            let (csz, ssz) = (c.zenith.cos(), c.zenith.sin());
            let sun_cs = (azimuth.cos(), azimuth.sin());
            for i in 1..sky.len() {
                let (a, az) = (sky.altitude(i) as f64, sky.azimuth(i));
                let zeta = PI * 0.5 - a;
                let grad = 1.0 + p[0] * (p[1] / zeta.cos()).exp();
                let (c0, s0) = (csz * zeta.cos(), ssz * zeta.sin());
                let aas = (az as f64 - azimuth).abs();
                let sspa = (c0 + s0 * aas.cos()).clamp(-1., 1.).acos();
                let cg = sspa.cos();
                let lum = grad * (1.0 + p[2] * (p[3] * sspa).exp() + p[4] * cg * cg);
                let exact = if lum < 0. || lum.is_nan() {
                    0.
                } else {
                    lum as f32
                };
                let azcs = ((az as f64).cos(), (az as f64).sin());
                total += 1;
                if let Some(v) = fast_luminance(&p, grad, c0, s0, azcs, sun_cs) {
                    answered += 1;
                    assert_eq!(v.to_bits(), exact.to_bits(), "patch {i} lum {lum}");
                }
            }
        }
        eprintln!("fast path answered {answered} of {total}");
        assert!(
            answered as f64 > 0.99 * total as f64,
            "{answered} of {total}"
        );
    }
}
