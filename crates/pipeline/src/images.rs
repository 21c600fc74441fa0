//! Luminance images out: RGB radiance pixels as Radiance RGBE (.hdr, with
//! the view in the header) or OpenEXR (32-bit or 16-bit floats), encoded
//! in memory so that callers can write them atomically.

pub use crate::project::config::ImageFormat;

/// The view options of a view file's text (its first line with `-v`
/// options, without the program name), as a VIEW= line carries them.
pub fn view_args(vf_text: &str) -> String {
    vf_text
        .lines()
        .find(|l| l.contains("-v"))
        .unwrap_or("")
        .split_whitespace()
        .skip_while(|w| !w.starts_with('-'))
        .collect::<Vec<_>>()
        .join(" ")
}

/// RGB radiance pixels (scanlines from the top) as an image file: Radiance
/// RGBE with the view in its header (so evalglare and pcomb know the
/// projection), or 32-bit float OpenEXR.
pub fn encode(
    pixels: &[f32],
    xres: usize,
    yres: usize,
    format: ImageFormat,
    view_args: &str,
) -> Result<Vec<u8>, String> {
    let img = image::Rgb32FImage::from_raw(xres as u32, yres as u32, pixels.to_vec()).ok_or_else(
        || {
            format!(
                "{} values do not make a {xres}x{yres} RGB image",
                pixels.len()
            )
        },
    )?;
    let mut out = std::io::Cursor::new(Vec::new());
    let fmt = match format {
        ImageFormat::Hdr => image::ImageFormat::Hdr,
        ImageFormat::Exr => image::ImageFormat::OpenExr,
        ImageFormat::ExrHalf => return exr_half(pixels, xres, yres),
    };
    image::DynamicImage::ImageRgb32F(img)
        .write_to(&mut out, fmt)
        .map_err(|e| e.to_string())?;
    let bytes = out.into_inner();
    if format == ImageFormat::Hdr && !view_args.is_empty() {
        // Insert VIEW= after the first header line.
        if let Some(nl) = bytes.iter().position(|&b| b == b'\n') {
            let mut v = bytes[..=nl].to_vec();
            v.extend_from_slice(format!("VIEW= {view_args}\n").as_bytes());
            v.extend_from_slice(&bytes[nl + 1..]);
            return Ok(v);
        }
    }
    Ok(bytes)
}

/// RGB pixels as a half-float OpenEXR file (values above 65504 clip).
fn exr_half(pixels: &[f32], xres: usize, yres: usize) -> Result<Vec<u8>, String> {
    use exr::prelude::*;
    if pixels.len() != xres * yres * 3 {
        return Err(format!(
            "{} values do not make a {xres}x{yres} RGB image",
            pixels.len()
        ));
    }
    let half = |v: f32| f16::from_f32(v.clamp(0.0, 65504.0));
    let image = Image::from_channels(
        (xres, yres),
        SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let i = (y * xres + x) * 3;
            (half(pixels[i]), half(pixels[i + 1]), half(pixels[i + 2]))
        }),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut out)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}
