//! The values behind the pictures, read from the results files when asked
//! and never whole: one hour of a grid (a row of its hours x sensors
//! matrix, read at the header's offset), one sensor's year (a column: one
//! small read per hour), and passes over the rows that keep only
//! per-hour or per-sensor sums (the share of sensors at or above a level
//! each hour; DA, cDA and UDI of every sensor for thresholds chosen in
//! the page). Memory is a row of the matrix plus the answer, whatever the
//! grid's size.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use daylight_matrix::io::{read_header_of, Format};

use crate::ViewerError;

/// Rows read per buffered pass step (a band of the matrix).
const PASS_BUFFER: usize = 4 << 20;

/// A Radiance matrix file of one component (lux), located: where its
/// binary data start and how its values are stored.
#[derive(Clone, Debug)]
pub struct MatrixFile {
    /// The file.
    pub path: PathBuf,
    /// Rows (hours).
    pub rows: usize,
    /// Columns (sensors).
    pub cols: usize,
    /// Byte offset of the first value.
    offset: u64,
    /// Bytes per value (4: float, 8: double).
    width: usize,
    big_endian: bool,
}

impl MatrixFile {
    /// Reads and checks the header of `path` (binary float or double, one
    /// component); the data start where the header ends, which is the
    /// file's length less the data's (the header's claim is checked
    /// against the length by the matrix crate).
    pub fn open(path: &Path) -> Result<MatrixFile, ViewerError> {
        let h = read_header_of(path).map_err(|e| ViewerError::Format {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let bad = |message: String| ViewerError::Format {
            path: path.to_path_buf(),
            message,
        };
        let width = match h.format {
            Some(Format::Float) => 4,
            Some(Format::Double) => 8,
            f => {
                return Err(bad(format!(
                    "FORMAT={}: only float and double matrices are served",
                    f.map_or("ascii", Format::header_name)
                )))
            }
        };
        if h.ncomp.unwrap_or(3) != 1 {
            return Err(bad(format!(
                "NCOMP={}: one component (lux) expected",
                h.ncomp.unwrap_or(3)
            )));
        }
        let (Some(rows), Some(cols)) = (h.rows, h.cols) else {
            return Err(bad("NROWS and NCOLS expected in the header".into()));
        };
        let len = std::fs::metadata(path)
            .map_err(ViewerError::io(path))?
            .len();
        let data = (rows as u64) * (cols as u64) * width as u64;
        let offset = len
            .checked_sub(data)
            .ok_or_else(|| bad("shorter than its header says".into()))?;
        Ok(MatrixFile {
            path: path.to_path_buf(),
            rows,
            cols,
            offset,
            width,
            big_endian: h.big_endian.unwrap_or(cfg!(target_endian = "big")),
        })
    }

    fn decode(&self, b: &[u8], out: &mut Vec<f32>) {
        out.clear();
        match (self.width, self.big_endian) {
            (4, false) => out.extend(
                b.chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            ),
            (4, true) => out.extend(
                b.chunks_exact(4)
                    .map(|c| f32::from_be_bytes([c[0], c[1], c[2], c[3]])),
            ),
            (_, big) => out.extend(b.chunks_exact(8).map(|c| {
                let a: [u8; 8] = c.try_into().expect("8 bytes");
                (if big {
                    f64::from_be_bytes(a)
                } else {
                    f64::from_le_bytes(a)
                }) as f32
            })),
        }
    }

    fn file(&self) -> Result<File, ViewerError> {
        File::open(&self.path).map_err(ViewerError::io(&self.path))
    }

    /// The values of row `row` (one hour, every sensor).
    pub fn row(&self, row: usize) -> Result<Vec<f32>, ViewerError> {
        if row >= self.rows {
            return Err(ViewerError::NotFound(format!("row {row} of {}", self.rows)));
        }
        let mut f = self.file()?;
        let bytes = self.cols * self.width;
        f.seek(SeekFrom::Start(self.offset + (row * bytes) as u64))
            .map_err(ViewerError::io(&self.path))?;
        let mut b = vec![0u8; bytes];
        f.read_exact(&mut b).map_err(ViewerError::io(&self.path))?;
        let mut out = Vec::with_capacity(self.cols);
        self.decode(&b, &mut out);
        Ok(out)
    }

    /// The values of column `col` (one sensor, every hour): one read per
    /// row when rows are long, a pass when they are short.
    pub fn column(&self, col: usize) -> Result<Vec<f32>, ViewerError> {
        if col >= self.cols {
            return Err(ViewerError::NotFound(format!(
                "column {col} of {}",
                self.cols
            )));
        }
        let mut out = Vec::with_capacity(self.rows);
        if self.cols * self.width <= 4096 {
            self.pass(|_, row| out.push(row[col]))?;
            return Ok(out);
        }
        let mut f = self.file()?;
        let mut b = vec![0u8; self.width];
        let mut v = Vec::with_capacity(1);
        for r in 0..self.rows {
            let at = self.offset + ((r * self.cols + col) * self.width) as u64;
            f.seek(SeekFrom::Start(at))
                .map_err(ViewerError::io(&self.path))?;
            f.read_exact(&mut b).map_err(ViewerError::io(&self.path))?;
            self.decode(&b, &mut v);
            out.push(v[0]);
        }
        Ok(out)
    }

    /// Calls `each(row, values)` for every row in order, reading the file
    /// once through a bounded buffer.
    pub fn pass(&self, mut each: impl FnMut(usize, &[f32])) -> Result<(), ViewerError> {
        let mut f = self.file()?;
        f.seek(SeekFrom::Start(self.offset))
            .map_err(ViewerError::io(&self.path))?;
        let mut r = BufReader::with_capacity(PASS_BUFFER, f);
        let mut b = vec![0u8; self.cols * self.width];
        let mut v = Vec::with_capacity(self.cols);
        for row in 0..self.rows {
            r.read_exact(&mut b).map_err(ViewerError::io(&self.path))?;
            self.decode(&b, &mut v);
            each(row, &v);
        }
        Ok(())
    }

    /// Per row: the share of sensors (weighted by `areas` where given) at
    /// or above `lux`, and the row's largest value.
    pub fn share_above(
        &self,
        lux: f32,
        areas: Option<&[f32]>,
    ) -> Result<(Vec<f32>, Vec<f32>), ViewerError> {
        let total: f64 = areas.map_or(self.cols as f64, |a| a.iter().map(|&x| x as f64).sum());
        let mut share = Vec::with_capacity(self.rows);
        let mut max = Vec::with_capacity(self.rows);
        self.pass(|_, row| {
            let above: f64 = match areas {
                Some(a) => row
                    .iter()
                    .zip(a)
                    .filter(|(v, _)| **v >= lux)
                    .map(|(_, &w)| w as f64)
                    .sum(),
                None => row.iter().filter(|v| **v >= lux).count() as f64,
            };
            share.push(if total > 0.0 {
                (above / total) as f32
            } else {
                0.0
            });
            max.push(row.iter().copied().fold(0.0, f32::max));
        })?;
        Ok((share, max))
    }

    /// Per sensor over the rows where `hours` is set (`None`: the rows
    /// where some sensor has light): DA (share of hours
    /// at or above `da`), cDA (mean of min(E / da, 1)), UDI below, within
    /// and above `[low, high]` (below `low`; `low..=high`; above `high`),
    /// as fractions, in that order (`5 x cols` values).
    pub fn sensor_metrics(
        &self,
        hours: Option<&[bool]>,
        da: f32,
        low: f32,
        high: f32,
    ) -> Result<Vec<f32>, ViewerError> {
        let n = self.cols;
        let mut counts = vec![0u32; 4 * n];
        let mut cda = vec![0f64; n];
        let mut used = 0u32;
        self.pass(|r, row| {
            let counted = match hours {
                Some(h) => h.get(r).copied().unwrap_or(false),
                None => row.iter().any(|&e| e > 0.0),
            };
            if !counted {
                return;
            }
            used += 1;
            for (s, &e) in row.iter().enumerate() {
                let c = &mut counts[4 * s..4 * s + 4];
                c[0] += u32::from(e >= da);
                c[1] += u32::from(e < low);
                c[2] += u32::from(e >= low && e <= high);
                c[3] += u32::from(e > high);
                cda[s] += if da > 0.0 {
                    (e / da).min(1.0) as f64
                } else {
                    1.0
                };
            }
        })?;
        let d = used.max(1) as f32;
        let mut out = vec![0f32; 5 * n];
        for s in 0..n {
            out[s] = counts[4 * s] as f32 / d;
            out[n + s] = (cda[s] / used.max(1) as f64) as f32;
            out[2 * n + s] = counts[4 * s + 1] as f32 / d;
            out[3 * n + s] = counts[4 * s + 2] as f32 / d;
            out[4 * n + s] = counts[4 * s + 3] as f32 / d;
        }
        Ok(out)
    }
}

/// A view's image as luminance: width, height and cd/m2 per pixel from
/// the top scanline.
pub struct Luminance {
    /// Pixels per scanline.
    pub width: usize,
    /// Scanlines.
    pub height: usize,
    /// cd/m2, row-major from the top.
    pub values: Vec<f32>,
}

/// Decodes a Radiance HDR (RGBE, the exposure removed) or OpenEXR image
/// of radiance into luminance (179 (0.265 R + 0.670 G + 0.065 B), as
/// Radiance's `luminance`).
pub fn luminance(path: &Path) -> Result<Luminance, ViewerError> {
    let bad = |message: String| ViewerError::Format {
        path: path.to_path_buf(),
        message,
    };
    if path.extension().is_some_and(|e| e == "exr") {
        let img = image::open(path)
            .map_err(|e| bad(e.to_string()))?
            .into_rgb32f();
        let (w, h) = (img.width() as usize, img.height() as usize);
        let values = img
            .pixels()
            .map(|p| daylight_metrics::hdr::luminance(p.0) as f32)
            .collect();
        return Ok(Luminance {
            width: w,
            height: h,
            values,
        });
    }
    let img = daylight_metrics::hdr::HdrImage::read(path).map_err(|e| bad(e.to_string()))?;
    Ok(Luminance {
        width: img.width,
        height: img.height,
        values: img
            .pixels
            .iter()
            .map(|&p| daylight_metrics::hdr::luminance(p) as f32)
            .collect(),
    })
}
