//! Pictures: false-colour maps of a grid metric, temporal maps (day of
//! year x hour), and false-colour luminance pictures, each with a legend
//! (colour bar, scale, unit), as PNG.
//!
//! Drawn with plotters into an RGB buffer (no window system, no browser)
//! and encoded with the `image` crate. Text uses an embedded font
//! (DejaVu Sans Mono, assets/, its licence beside it) registered with
//! plotters' ab_glyph backend, so nothing depends on the machine's fonts.
//!
//! Colours come from one [`ColorScale`] (a five-stop viridis-like ramp,
//! linear or logarithmic between `min` and `max`, clamped outside), so a
//! test can decode a PNG and check that a sensor, a cell or the legend's
//! ends have exactly the colour of their value. Every function returns a
//! [`Layout`] that says where things were drawn.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use crate::error::{MetricsError, Result};

/// The embedded font.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");
static REGISTER: Once = Once::new();

fn font_ready() {
    REGISTER.call_once(|| {
        // The font is embedded and known to parse; a failure would show as
        // missing text, which the picture tests catch.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Registers the embedded font as plotters' "sans-serif", once, for
/// charts drawn outside this module (the accuracy study's plot).
pub fn register_font() {
    font_ready();
}

/// Ramp stops (viridis at 0, 1/4, 1/2, 3/4, 1).
const STOPS: [[u8; 3]; 5] = [
    [68, 1, 84],
    [59, 82, 139],
    [33, 145, 140],
    [94, 201, 98],
    [253, 231, 37],
];

/// A colour scale from `min` to `max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorScale {
    /// Value at the bottom of the ramp.
    pub min: f64,
    /// Value at the top.
    pub max: f64,
    /// Logarithmic between min and max (both must be > 0).
    pub log: bool,
}

impl ColorScale {
    /// A linear scale.
    pub fn linear(min: f64, max: f64) -> ColorScale {
        ColorScale {
            min,
            max,
            log: false,
        }
    }

    /// A logarithmic scale.
    pub fn log(min: f64, max: f64) -> ColorScale {
        ColorScale {
            min,
            max,
            log: true,
        }
    }

    fn check(&self) -> Result<()> {
        let ok = self.min.is_finite()
            && self.max.is_finite()
            && self.max > self.min
            && (!self.log || self.min > 0.0);
        if ok {
            Ok(())
        } else {
            Err(MetricsError::parameter(format!(
                "colour scale {} .. {}{}: need min < max{}",
                self.min,
                self.max,
                if self.log { " (log)" } else { "" },
                if self.log { ", min > 0" } else { "" }
            )))
        }
    }

    /// Position of `v` on the ramp, 0..1 (clamped; NaN is 0).
    pub fn fraction(&self, v: f64) -> f64 {
        let f = if self.log {
            (v.max(f64::MIN_POSITIVE).ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (v - self.min) / (self.max - self.min)
        };
        if f.is_nan() {
            0.0
        } else {
            f.clamp(0.0, 1.0)
        }
    }

    /// The colour of `v`.
    pub fn color(&self, v: f64) -> [u8; 3] {
        ramp(self.fraction(v))
    }

    /// The value at ramp position `f` (0..1).
    pub fn value_at(&self, f: f64) -> f64 {
        if self.log {
            (self.min.ln() + f * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + f * (self.max - self.min)
        }
    }
}

/// The ramp colour at `f` in 0..1.
pub fn ramp(f: f64) -> [u8; 3] {
    let x = f.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let t = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [0, 1, 2].map(|k| (a[k] as f64 + t * (b[k] as f64 - a[k] as f64)).round() as u8)
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// Where a picture's parts were drawn (pixels from the top left).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Picture width.
    pub width: u32,
    /// Picture height.
    pub height: u32,
    /// The colour bar: left, top, right, bottom (inclusive); its top is the
    /// scale's max, its bottom the min.
    pub legend: (u32, u32, u32, u32),
    /// For a grid map: the centre pixel of each sensor's square. For a
    /// temporal map: the centre of each day's column at hour 0 is not kept;
    /// use [`temporal_cell_centre`].
    pub points: Vec<(u32, u32)>,
    /// The plot area: left, top, right, bottom.
    pub plot: (u32, u32, u32, u32),
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_err<E: std::fmt::Debug>(e: E) -> MetricsError {
    MetricsError::picture(format!("drawing failed: {e:?}"))
}

/// Rectangles are filled up to, not including, their second corner, so
/// cells of size `c` at multiples of `c` tile without gaps.
///
/// Draws the colour bar at `(x0, y0)..(x1, y1)` with 5 labelled ticks and
/// the unit above it.
fn legend(
    area: &Area<'_>,
    scale: &ColorScale,
    bar: (i32, i32, i32, i32),
    unit: &str,
) -> Result<()> {
    let (x0, y0, x1, y1) = bar;
    let h = (y1 - y0).max(1);
    for y in y0..=y1 {
        let c = rgb(ramp((y1 - y) as f64 / h as f64));
        for x in x0..=x1 {
            area.draw_pixel((x, y), &c).map_err(draw_err)?;
        }
    }
    area.draw(&Rectangle::new([(x0 - 1, y0 - 1), (x1 + 1, y1 + 1)], BLACK))
        .map_err(draw_err)?;
    let style = ("sans-serif", 13).into_font().color(&BLACK);
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let y = y1 - (f * h as f64).round() as i32;
        let v = scale.value_at(f);
        // Whole numbers when the ticks are far enough apart (or logarithmic).
        let label = if scale.log || scale.max - scale.min >= 20.0 {
            format!("{v:.0}")
        } else {
            format!("{v:.2}")
        };
        area.draw(&PathElement::new(vec![(x1 + 1, y), (x1 + 5, y)], BLACK))
            .map_err(draw_err)?;
        area.draw(&Text::new(label, (x1 + 8, y - 6), style.clone()))
            .map_err(draw_err)?;
    }
    area.draw(&Text::new(unit.to_string(), (x0 - 4, y0 - 22), style))
        .map_err(draw_err)?;
    Ok(())
}

fn save_png(path: &Path, buf: &[u8], w: u32, h: u32) -> Result<()> {
    image::save_buffer(path, buf, w, h, image::ColorType::Rgb8)
        .map_err(|e| MetricsError::picture(format!("writing PNG: {e}")).in_file(path))
}

/// A false-colour map of one value per sensor, sensors placed by their
/// `(x, y)` (plan view, +y up), each a square of the grid spacing (the
/// smallest distance between two sensors), with a legend.
pub fn grid_map(
    path: impl AsRef<Path>,
    points: &[(f64, f64)],
    values: &[f64],
    scale: &ColorScale,
    title: &str,
    unit: &str,
) -> Result<Layout> {
    scale.check()?;
    if points.len() != values.len() || points.is_empty() {
        return Err(MetricsError::dimensions(format!(
            "{} sensor positions and {} values",
            points.len(),
            values.len()
        )));
    }
    font_ready();
    let (w, h) = (760u32, 560u32);
    let (px0, py0, px1, py1) = (20i32, 40i32, 600i32, 540i32);
    let (xmin, xmax, ymin, ymax) = points.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |a, p| (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1)),
    );
    let mut spacing = f64::INFINITY;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            let d = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            if d > 1e-9 {
                spacing = spacing.min(d);
            }
        }
    }
    if !spacing.is_finite() {
        spacing = 1.0;
    }
    // World extent with half a cell around, equal scale on both axes.
    let (wx, wy) = (xmax - xmin + spacing, ymax - ymin + spacing);
    let s = ((px1 - px0) as f64 / wx).min((py1 - py0) as f64 / wy);
    let ox = px0 as f64 + ((px1 - px0) as f64 - s * wx) / 2.0;
    let oy = py0 as f64 + ((py1 - py0) as f64 - s * wy) / 2.0;
    let to_px = |x: f64, y: f64| -> (f64, f64) {
        (
            ox + (x - xmin + spacing / 2.0) * s,
            oy + (ymax - y + spacing / 2.0) * s,
        )
    };
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let mut centres = Vec::with_capacity(points.len());
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        area.fill(&WHITE).map_err(draw_err)?;
        let half = spacing * s / 2.0;
        for (p, &v) in points.iter().zip(values) {
            let (cx, cy) = to_px(p.0, p.1);
            let r = [
                ((cx - half).round() as i32, (cy - half).round() as i32),
                ((cx + half).round() as i32, (cy + half).round() as i32),
            ];
            area.draw(&Rectangle::new(r, rgb(scale.color(v)).filled()))
                .map_err(draw_err)?;
            centres.push((cx.round() as u32, cy.round() as u32));
        }
        let style = ("sans-serif", 16).into_font().color(&BLACK);
        area.draw(&Text::new(title.to_string(), (px0, 10), style))
            .map_err(draw_err)?;
        legend(&area, scale, (640, 80, 665, 500), unit)?;
        area.present().map_err(draw_err)?;
    }
    save_png(path.as_ref(), &buf, w, h)?;
    Ok(Layout {
        width: w,
        height: h,
        legend: (640, 80, 665, 500),
        points: centres,
        plot: (px0 as u32, py0 as u32, px1 as u32, py1 as u32),
    })
}

/// Plot area of a temporal map: left, top, and the cell size (3 x 12).
const TM: (u32, u32, u32, u32) = (60, 40, 3, 12);

/// The centre pixel of day `day` (0..365), clock hour `hour` (0..24) in a
/// temporal map (hour 0 at the top).
pub fn temporal_cell_centre(day: usize, hour: usize) -> (u32, u32) {
    (
        TM.0 + day as u32 * TM.2 + TM.2 / 2,
        TM.1 + hour as u32 * TM.3 + TM.3 / 2,
    )
}

/// A temporal map of an hourly series of 8760 values: days of the year
/// across, hours of the day down, with month ticks and a legend.
pub fn temporal_map(
    path: impl AsRef<Path>,
    series: &[f64],
    scale: &ColorScale,
    title: &str,
    unit: &str,
) -> Result<Layout> {
    scale.check()?;
    if series.len() != 8760 {
        return Err(MetricsError::dimensions(format!(
            "a temporal map needs 8760 hourly values, got {}",
            series.len()
        )));
    }
    font_ready();
    let (x0, y0, cw, ch) = TM;
    let (pw, ph) = (365 * cw, 24 * ch);
    let (w, h) = (x0 + pw + 150, y0 + ph + 40);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        area.fill(&WHITE).map_err(draw_err)?;
        for (i, &v) in series.iter().enumerate() {
            let (d, hr) = (i / 24, i % 24);
            let (cx, cy) = (x0 + d as u32 * cw, y0 + hr as u32 * ch);
            area.draw(&Rectangle::new(
                [(cx as i32, cy as i32), ((cx + cw) as i32, (cy + ch) as i32)],
                rgb(scale.color(v)).filled(),
            ))
            .map_err(draw_err)?;
        }
        let style = ("sans-serif", 13).into_font().color(&BLACK);
        let month_days = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
        let names = ["J", "F", "M", "A", "M", "J", "J", "A", "S", "O", "N", "D"];
        for (d, n) in month_days.iter().zip(names) {
            let x = (x0 + d * cw) as i32;
            area.draw(&Text::new(n, (x + 2, (y0 + ph + 8) as i32), style.clone()))
                .map_err(draw_err)?;
        }
        for hr in (0..=24).step_by(6) {
            let y = (y0 + hr * ch) as i32;
            area.draw(&Text::new(format!("{hr:02}h"), (14, y - 6), style.clone()))
                .map_err(draw_err)?;
        }
        area.draw(&Text::new(
            title.to_string(),
            (x0 as i32, 10),
            ("sans-serif", 16).into_font().color(&BLACK),
        ))
        .map_err(draw_err)?;
        let lx = (x0 + pw + 30) as i32;
        legend(
            &area,
            scale,
            (lx, y0 as i32 + 20, lx + 20, (y0 + ph) as i32),
            unit,
        )?;
        area.present().map_err(draw_err)?;
    }
    save_png(path.as_ref(), &buf, w, h)?;
    let lx = x0 + pw + 30;
    Ok(Layout {
        width: w,
        height: h,
        legend: (lx, y0 + 20, lx + 20, y0 + ph),
        points: Vec::new(),
        plot: (x0, y0, x0 + pw, y0 + ph),
    })
}

/// A false-colour picture of per-pixel luminances (`width x height`, top
/// scanline first), each pixel magnified `zoom` times, with a legend.
/// Pixels marked `false` in `mask` (outside the view) are black.
pub fn luminance_map(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    lum: &[f64],
    mask: Option<&[bool]>,
    scale: &ColorScale,
    title: &str,
) -> Result<Layout> {
    scale.check()?;
    if lum.len() != width * height || mask.is_some_and(|m| m.len() != lum.len()) {
        return Err(MetricsError::dimensions(format!(
            "{} luminances for a {width} x {height} picture",
            lum.len()
        )));
    }
    font_ready();
    let zoom = (512 / width.max(height)).max(1) as u32;
    let (x0, y0) = (10u32, 40u32);
    let (pw, ph) = (width as u32 * zoom, height as u32 * zoom);
    let (w, h) = (x0 + pw + 150, (y0 + ph + 20).max(300));
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let mut points = Vec::new();
    {
        let area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        area.fill(&WHITE).map_err(draw_err)?;
        for row in 0..height {
            for col in 0..width {
                let i = row * width + col;
                let c = if mask.is_some_and(|m| !m[i]) {
                    [0, 0, 0]
                } else {
                    scale.color(lum[i])
                };
                let (cx, cy) = (x0 + col as u32 * zoom, y0 + row as u32 * zoom);
                area.draw(&Rectangle::new(
                    [
                        (cx as i32, cy as i32),
                        ((cx + zoom) as i32, (cy + zoom) as i32),
                    ],
                    rgb(c).filled(),
                ))
                .map_err(draw_err)?;
                if row == height / 2 && col == width / 2 {
                    points.push((cx + zoom / 2, cy + zoom / 2));
                }
            }
        }
        area.draw(&Text::new(
            title.to_string(),
            (x0 as i32, 10),
            ("sans-serif", 16).into_font().color(&BLACK),
        ))
        .map_err(draw_err)?;
        let lx = (x0 + pw + 30) as i32;
        legend(
            &area,
            scale,
            (lx, y0 as i32 + 20, lx + 20, (y0 + ph) as i32 - 10),
            "cd/m2",
        )?;
        area.present().map_err(draw_err)?;
    }
    save_png(path.as_ref(), &buf, w, h)?;
    let lx = x0 + pw + 30;
    Ok(Layout {
        width: w,
        height: h,
        legend: (lx, y0 + 20, lx + 20, y0 + ph - 10),
        points,
        plot: (x0, y0, x0 + pw, y0 + ph),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_ends_and_middle() {
        let s = ColorScale::linear(0.0, 100.0);
        assert_eq!(s.color(0.0), STOPS[0]);
        assert_eq!(s.color(100.0), STOPS[4]);
        assert_eq!(s.color(50.0), STOPS[2]);
        assert_eq!(s.color(-5.0), STOPS[0]);
        assert_eq!(s.color(f64::NAN), STOPS[0]);
        let l = ColorScale::log(10.0, 10000.0);
        assert!((l.fraction(100.0) - 1.0 / 3.0).abs() < 1e-12);
        assert!((l.value_at(0.5) - 316.227_766).abs() < 1e-3);
        assert!(ColorScale::log(0.0, 1.0).check().is_err());
        assert!(ColorScale::linear(1.0, 1.0).check().is_err());
    }
}
