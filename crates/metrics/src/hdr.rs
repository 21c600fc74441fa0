//! Radiance HDR (RGBE) pictures: read and write, with the header.
//!
//! Written here rather than taken from the `image` crate because glare
//! evaluation needs what `image` drops: the header's `VIEW=` lines (the
//! projection and its angles) and `EXPOSURE=` (pixel values are divided
//! by the product of all exposures, as Radiance's readers do), and the
//! decoding must be Radiance's `colr_color`, which reads a mantissa `m`
//! with exponent `e` as `(m + 0.5) 2^(e - 136)` (the `image` crate leaves
//! out the half step, a 0.2-0.4% bias).
//!
//! Conventions: pixels are stored row-major from the top scanline (the
//! file's order for the standard `-Y N +X M` resolution string), each an
//! RGB triple in Radiance's radiometric units (luminance is
//! 179 (0.265 R + 0.670 G + 0.065 B) cd/m2). Both the run-length encoded
//! scanlines of Radiance 2.0 and the old flat/repeat format are read;
//! writing uses run-length encoding.

use std::io::{BufRead, Read, Write};
use std::path::Path;

use daylight_scene::view::View;

use crate::error::{MetricsError, Result};

/// Radiance's luminous efficacy of white light (`WHTEFFICACY`), lm/W.
pub const WHITE_EFFICACY: f64 = 179.0;
/// Radiance's `CIE_rf`, `CIE_gf`, `CIE_bf`: the luminance weights of R, G, B
/// (standard primaries), as `luminance()` in color.h uses them.
pub const CIE_RGB: [f64; 3] = [0.265_074_126, 0.670_114_631, 0.064_811_243];

/// Luminance in cd/m2 of a Radiance RGB radiance (Radiance's `luminance`).
pub fn luminance(rgb: [f32; 3]) -> f64 {
    WHITE_EFFICACY
        * (CIE_RGB[0] * rgb[0] as f64 + CIE_RGB[1] * rgb[1] as f64 + CIE_RGB[2] * rgb[2] as f64)
}

/// A Radiance picture in memory.
#[derive(Clone, Debug)]
pub struct HdrImage {
    /// Pixels per scanline.
    pub width: usize,
    /// Scanlines.
    pub height: usize,
    /// `width * height` RGB values, top scanline first, exposure removed.
    pub pixels: Vec<[f32; 3]>,
    /// The view from the header's `VIEW=` lines (applied in order), if any.
    pub view: Option<View>,
    /// The header lines as read (without the blank line and resolution).
    pub header: Vec<String>,
}

impl HdrImage {
    /// A black picture of `width x height` with `view`.
    pub fn new(width: usize, height: usize, view: Option<View>) -> Self {
        HdrImage {
            width,
            height,
            pixels: vec![[0.0; 3]; width * height],
            view,
            header: Vec::new(),
        }
    }

    /// The pixel in column `x` of scanline `row` (0 = top).
    pub fn pixel(&self, x: usize, row: usize) -> [f32; 3] {
        self.pixels[row * self.width + x]
    }

    /// Luminance (cd/m2) of every pixel, in pixel order.
    pub fn luminances(&self) -> Vec<f64> {
        self.pixels.iter().map(|&p| luminance(p)).collect()
    }

    /// Reads a picture file.
    pub fn read(path: impl AsRef<Path>) -> Result<HdrImage> {
        let path = path.as_ref();
        let f = std::fs::File::open(path).map_err(|e| MetricsError::from(e).in_file(path))?;
        HdrImage::read_from(std::io::BufReader::new(f)).map_err(|e| e.in_file(path))
    }

    /// Reads a picture from any buffered source.
    pub fn read_from(mut r: impl BufRead) -> Result<HdrImage> {
        let mut header = Vec::new();
        let mut line = Vec::new();
        let mut exposure = 1.0f64;
        let mut view_text = String::new();
        let mut n = 0usize;
        loop {
            line.clear();
            if r.read_until(b'\n', &mut line)? == 0 {
                return Err(MetricsError::parse("the file ends inside the header").at_line(n + 1));
            }
            n += 1;
            let text = String::from_utf8_lossy(&line);
            let text = text.trim_end_matches(['\n', '\r']);
            if n == 1 {
                if !text.starts_with("#?") {
                    return Err(MetricsError::parse(format!(
                        "not a Radiance picture: first line \"{text}\", expected \"#?RADIANCE\""
                    ))
                    .at_line(1));
                }
                header.push(text.to_string());
                continue;
            }
            if text.is_empty() {
                break;
            }
            if let Some(v) = text.strip_prefix("EXPOSURE=") {
                let e: f64 = v.trim().parse().map_err(|_| {
                    MetricsError::parse(format!("bad EXPOSURE value \"{}\"", v.trim())).at_line(n)
                })?;
                if !(e.is_finite() && e > 0.0) {
                    return Err(
                        MetricsError::parse(format!("EXPOSURE must be positive, got {e}"))
                            .at_line(n),
                    );
                }
                exposure *= e;
            } else if let Some(f) = text.strip_prefix("FORMAT=") {
                if f.trim() != "32-bit_rle_rgbe" {
                    return Err(MetricsError::parse(format!(
                        "unsupported picture format \"{}\" (only 32-bit_rle_rgbe)",
                        f.trim()
                    ))
                    .at_line(n));
                }
            } else if text.starts_with("VIEW=") {
                view_text.push_str(text);
                view_text.push('\n');
            }
            header.push(text.to_string());
        }
        line.clear();
        r.read_until(b'\n', &mut line)?;
        n += 1;
        let res = String::from_utf8_lossy(&line).trim().to_string();
        let w: Vec<&str> = res.split_whitespace().collect();
        let bad_res = || {
            MetricsError::parse(format!(
                "resolution \"{res}\": only \"-Y height +X width\" is supported"
            ))
            .at_line(n)
        };
        if w.len() != 4 || w[0] != "-Y" || w[2] != "+X" {
            return Err(bad_res());
        }
        let height: usize = w[1].parse().map_err(|_| bad_res())?;
        let width: usize = w[3].parse().map_err(|_| bad_res())?;
        if width == 0 || height == 0 || width > 1 << 16 || height > 1 << 16 {
            return Err(bad_res());
        }
        let view = if view_text.is_empty() {
            None
        } else {
            let mut v = View::default();
            v.apply_file_text(&view_text, Path::new("header"))
                .map_err(|e| MetricsError::view(format!("header VIEW: {e}")))?;
            Some(v)
        };
        let mut pixels = Vec::with_capacity(width * height);
        let mut scan = vec![[0u8; 4]; width];
        let scale = 1.0 / exposure;
        for row in 0..height {
            read_scanline(&mut r, &mut scan)
                .map_err(|e| MetricsError::parse(format!("scanline {row} of {height}: {e}")))?;
            for c in &scan {
                let rgb = colr_color(*c);
                pixels.push(rgb.map(|v| (v as f64 * scale) as f32));
            }
        }
        Ok(HdrImage {
            width,
            height,
            pixels,
            view,
            header,
        })
    }

    /// Writes the picture (run-length encoded), with `VIEW=` from
    /// [`HdrImage::view`] and the header lines in `extra`.
    pub fn write(&self, path: impl AsRef<Path>, extra: &[&str]) -> Result<()> {
        let path = path.as_ref();
        let mut buf = Vec::new();
        self.write_to(&mut buf, extra)?;
        std::fs::write(path, buf).map_err(|e| MetricsError::from(e).in_file(path))
    }

    /// Writes the picture to `w`.
    pub fn write_to(&self, mut w: impl Write, extra: &[&str]) -> Result<()> {
        writeln!(w, "#?RADIANCE")?;
        for e in extra {
            writeln!(w, "{e}")?;
        }
        if let Some(v) = &self.view {
            writeln!(w, "VIEW= {}", view_options(v))?;
        }
        writeln!(w, "FORMAT=32-bit_rle_rgbe")?;
        writeln!(w)?;
        writeln!(w, "-Y {} +X {}", self.height, self.width)?;
        let mut out = Vec::new();
        for row in 0..self.height {
            let scan: Vec<[u8; 4]> = self.pixels[row * self.width..(row + 1) * self.width]
                .iter()
                .map(|&p| color_colr(p))
                .collect();
            write_scanline(&mut out, &scan);
        }
        w.write_all(&out)?;
        Ok(())
    }
}

/// A Radiance picture file of RGBE pixels already encoded (top scanline
/// first), with the header lines `header` (e.g. `VIEW= ...`) after
/// `#?RADIANCE`: run-length encoded as [`HdrImage::write_to`] writes it,
/// for callers that keep pictures as RGBE to save memory.
pub fn encode_colr(width: usize, height: usize, header: &[String], pixels: &[[u8; 4]]) -> Vec<u8> {
    let mut out = Vec::with_capacity(pixels.len() * 3 + 256);
    out.extend_from_slice(b"#?RADIANCE\n");
    for h in header {
        out.extend_from_slice(h.as_bytes());
        out.push(b'\n');
    }
    out.extend_from_slice(format!("FORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n").as_bytes());
    for row in pixels.chunks(width.max(1)).take(height) {
        write_scanline(&mut out, row);
    }
    out
}

/// The view as `-vt? -vp ... -vd ... -vu ... -vh -vv -vo -va -vs -vl`.
pub fn view_options(v: &View) -> String {
    format!(
        "-vt{} -vp {} {} {} -vd {} {} {} -vu {} {} {} -vh {} -vv {} -vo {} -va {} -vs {} -vl {}",
        v.kind.letter(),
        v.vp[0],
        v.vp[1],
        v.vp[2],
        v.vdir[0],
        v.vdir[1],
        v.vdir[2],
        v.vup[0],
        v.vup[1],
        v.vup[2],
        v.horiz,
        v.vert,
        v.vfore,
        v.vaft,
        v.hoff,
        v.voff
    )
}

/// Radiance's `colr_color`: RGBE to floating point, with the half step.
pub fn colr_color(c: [u8; 4]) -> [f32; 3] {
    if c[3] == 0 {
        return [0.0; 3];
    }
    let f = 2f64.powi(c[3] as i32 - (128 + 8));
    [0, 1, 2].map(|k| ((c[k] as f64 + 0.5) * f) as f32)
}

/// Radiance's `setcolr`: floating point to RGBE (negative values clip to 0).
pub fn color_colr(rgb: [f32; 3]) -> [u8; 4] {
    let rgb = rgb.map(|v| {
        if v.is_finite() && v > 0.0 {
            v as f64
        } else {
            0.0
        }
    });
    let d = rgb[0].max(rgb[1]).max(rgb[2]);
    if d <= 1e-32 {
        return [0; 4];
    }
    let (m, e) = frexp(d);
    let s = m * 255.9999 / d;
    [
        (rgb[0] * s) as u8,
        (rgb[1] * s) as u8,
        (rgb[2] * s) as u8,
        (e + 128).clamp(0, 255) as u8,
    ]
}

/// `frexp`: `d = m 2^e` with `m` in [0.5, 1).
fn frexp(d: f64) -> (f64, i32) {
    let mut e = d.abs().log2().floor() as i32 + 1;
    let mut m = d / 2f64.powi(e);
    // Correct rounding at exact powers of two.
    if m >= 1.0 {
        m /= 2.0;
        e += 1;
    } else if m < 0.5 {
        m *= 2.0;
        e -= 1;
    }
    (m, e)
}

fn read_exact(r: &mut impl Read, buf: &mut [u8]) -> std::result::Result<(), String> {
    r.read_exact(buf).map_err(|e| format!("truncated ({e})"))
}

/// Reads one scanline of `scan.len()` pixels (new RLE or old format).
fn read_scanline(r: &mut impl Read, scan: &mut [[u8; 4]]) -> std::result::Result<(), String> {
    let len = scan.len();
    let mut first = [0u8; 4];
    read_exact(r, &mut first)?;
    let new_rle = (8..=0x7fff).contains(&len)
        && first[0] == 2
        && first[1] == 2
        && first[2] & 0x80 == 0
        && ((first[2] as usize) << 8 | first[3] as usize) == len;
    if !new_rle {
        return read_old_scanline(r, scan, first);
    }
    for comp in 0..4 {
        let mut i = 0;
        while i < len {
            let mut code = [0u8; 1];
            read_exact(r, &mut code)?;
            let code = code[0] as usize;
            if code > 128 {
                let count = code - 128;
                if i + count > len {
                    return Err("run past the end of the scanline".into());
                }
                let mut v = [0u8; 1];
                read_exact(r, &mut v)?;
                for p in &mut scan[i..i + count] {
                    p[comp] = v[0];
                }
                i += count;
            } else {
                if code == 0 || i + code > len {
                    return Err("bad literal count".into());
                }
                let mut vals = vec![0u8; code];
                read_exact(r, &mut vals)?;
                for (p, v) in scan[i..i + code].iter_mut().zip(vals) {
                    p[comp] = v;
                }
                i += code;
            }
        }
    }
    Ok(())
}

/// The old format: flat RGBE, where `1 1 1 n` repeats the previous pixel
/// `n << shift` times (shift growing by 8 for consecutive repeats).
fn read_old_scanline(
    r: &mut impl Read,
    scan: &mut [[u8; 4]],
    first: [u8; 4],
) -> std::result::Result<(), String> {
    let len = scan.len();
    let mut i = 0;
    let mut shift = 0;
    let mut cur = first;
    loop {
        if cur[0] == 1 && cur[1] == 1 && cur[2] == 1 {
            if i == 0 {
                return Err("repeat before any pixel".into());
            }
            let count = (cur[3] as usize) << shift;
            if i + count > len {
                return Err("repeat past the end of the scanline".into());
            }
            let prev = scan[i - 1];
            for p in &mut scan[i..i + count] {
                *p = prev;
            }
            i += count;
            shift += 8;
        } else {
            scan[i] = cur;
            i += 1;
            shift = 0;
        }
        if i >= len {
            return Ok(());
        }
        read_exact(r, &mut cur)?;
    }
}

/// Appends one run-length encoded scanline (Radiance's `fwritecolrs`).
fn write_scanline(out: &mut Vec<u8>, scan: &[[u8; 4]]) {
    let len = scan.len();
    if !(8..=0x7fff).contains(&len) {
        for p in scan {
            out.extend_from_slice(p);
        }
        return;
    }
    out.extend_from_slice(&[2, 2, (len >> 8) as u8, (len & 0xff) as u8]);
    for comp in 0..4 {
        let vals: Vec<u8> = scan.iter().map(|p| p[comp]).collect();
        let mut i = 0;
        while i < len {
            // Length of the run starting at i.
            let mut run = 1;
            while i + run < len && run < 127 && vals[i + run] == vals[i] {
                run += 1;
            }
            if run >= 3 {
                out.push(128 + run as u8);
                out.push(vals[i]);
                i += run;
                continue;
            }
            // A literal stretch up to the next run of 3 or more.
            let start = i;
            let mut j = i;
            while j < len && j - start < 128 {
                if j + 2 < len && vals[j] == vals[j + 1] && vals[j] == vals[j + 2] {
                    break;
                }
                j += 1;
            }
            out.push((j - start) as u8);
            out.extend_from_slice(&vals[start..j]);
            i = j;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgbe_round_trip_keeps_three_digits() {
        for &v in &[1e-6f32, 0.01, 0.5, 1.0, 3.7, 179.0, 1e5] {
            let back = colr_color(color_colr([v, v * 0.5, v * 0.25]));
            assert!((back[0] - v).abs() / v < 0.01, "{v} -> {back:?}");
            assert!((back[2] - v * 0.25).abs() / v < 0.01);
        }
        assert_eq!(color_colr([0.0, -1.0, f32::NAN]), [0; 4]);
        assert_eq!(colr_color([0, 0, 0, 0]), [0.0; 3]);
    }

    #[test]
    fn picture_round_trip_with_view_and_runs() {
        let view = View::from_args("-vta -vp 1 2 3 -vd 0 -1 0 -vh 180 -vv 180").unwrap();
        let mut img = HdrImage::new(20, 3, Some(view));
        for (i, p) in img.pixels.iter_mut().enumerate() {
            // Runs (first half constant) and literals (second half varying).
            let v = if i % 20 < 10 { 2.0 } else { i as f32 };
            *p = [v, v, v];
        }
        let mut buf = Vec::new();
        img.write_to(&mut buf, &["EXPOSURE=2"]).unwrap();
        let back = HdrImage::read_from(&buf[..]).unwrap();
        assert_eq!((back.width, back.height), (20, 3));
        let v = back.view.unwrap();
        assert_eq!(v.kind.letter(), 'a');
        assert_eq!(v.vp, [1.0, 2.0, 3.0]);
        for (a, b) in img.pixels.iter().zip(&back.pixels) {
            // Exposure 2 halves the values read back.
            assert!((a[0] / 2.0 - b[0]).abs() <= 0.01 * a[0], "{a:?} {b:?}");
        }
    }

    #[test]
    fn old_flat_scanlines_with_repeats_are_read() {
        // Width 5: written flat; then a hand-made old-format line where
        // `1 1 1 3` repeats the previous pixel 3 times.
        let mut img = HdrImage::new(5, 1, None);
        img.pixels = vec![[1.0, 2.0, 4.0]; 5];
        let mut buf = Vec::new();
        img.write_to(&mut buf, &[]).unwrap();
        let back = HdrImage::read_from(&buf[..]).unwrap();
        assert_eq!(
            back.pixels,
            img.pixels
                .iter()
                .map(|&p| colr_color(color_colr(p)))
                .collect::<Vec<_>>()
        );
        let mut old = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 5\n".to_vec();
        old.extend_from_slice(&[128, 64, 32, 129, 10, 10, 10, 128, 1, 1, 1, 3]);
        let back = HdrImage::read_from(&old[..]).unwrap();
        assert_eq!(back.pixels[0], colr_color([128, 64, 32, 129]));
        assert_eq!(back.pixels[1], colr_color([10, 10, 10, 128]));
        assert_eq!(&back.pixels[2..], &[back.pixels[1]; 3]);
        // (m + 0.5) 2^(e - 136): Radiance's half step.
        assert_eq!(colr_color([128, 0, 0, 129])[0], 128.5 / 128.0);
    }

    #[test]
    fn bad_headers_name_the_line() {
        let e = HdrImage::read_from(&b"P6\n"[..]).unwrap_err();
        assert_eq!(e.line, Some(1));
        let e = HdrImage::read_from(&b"#?RADIANCE\nEXPOSURE=abc\n\n"[..]).unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.to_string().contains("EXPOSURE"), "{e}");
        let e = HdrImage::read_from(&b"#?RADIANCE\n\n+X 3 -Y 2\n"[..]).unwrap_err();
        assert_eq!(e.line, Some(3));
        let e = HdrImage::read_from(&b"#?RADIANCE\n\n-Y 1 +X 2\n\x01\x02"[..]).unwrap_err();
        assert!(e.to_string().contains("scanline 0"), "{e}");
    }
}
