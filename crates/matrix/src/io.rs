//! Radiance matrix files: reading and writing.
//!
//! The layout Radiance's tools (gendaymtx, rfluxmtx, rcontrib, dctimestep,
//! rmtxop) write and read:
//!
//! ```text
//! #?RADIANCE
//! gendaymtx -m 1 test.wea          <- the commands that made the file
//! NROWS=146
//! NCOLS=56
//! NCOMP=3
//! BigEndian=0                      <- binary formats only
//! FORMAT=ascii|float|double
//!                                  <- a blank line ends the header
//! data, row-major, components of an element adjacent
//! ```
//!
//! rcontrib writes no NROWS line unless run with `-y`, so a missing NROWS
//! (or NCOLS) is inferred from the data length, as Radiance's readers do.
//! Writes are atomic: data goes to a temporary file in the target's folder,
//! renamed over the target only when complete, so a failure leaves nothing
//! half-written.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{ErrorKind, MatrixError, NonFinite, SizeMismatch};
use crate::matrix::Matrix;

/// The data formats of a Radiance matrix file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Text, `%e` numbers separated by blanks.
    Ascii,
    /// 32-bit IEEE floats.
    Float,
    /// 64-bit IEEE floats.
    Double,
    /// 16-bit brain floats (bfloat16, `FORMAT=bfloat16`: the upper half of
    /// an f32, rounded to nearest): not one of Radiance's formats, the
    /// cache's compact one for coefficients whose Monte Carlo noise is far
    /// above its relative rounding of at most 2^-8 (0.4%). It keeps f32's
    /// range, so the tiny coefficients of a sun (1e-7 and below, subnormal
    /// in IEEE binary16) keep their relative precision, and integers up to
    /// 256 are exact. numpy reads it through `ml_dtypes.bfloat16`, or as
    /// `uint16` shifted into the high half of a `uint32` viewed as
    /// `float32`.
    BFloat16,
}

impl Format {
    /// The name used in the `FORMAT=` header line.
    pub fn header_name(self) -> &'static str {
        match self {
            Format::Ascii => "ascii",
            Format::Float => "float",
            Format::Double => "double",
            Format::BFloat16 => "bfloat16",
        }
    }

    /// Parses a `FORMAT=` value or a command-line name.
    pub fn from_name(s: &str) -> Option<Format> {
        match s.trim() {
            "ascii" | "a" => Some(Format::Ascii),
            "float" | "f" => Some(Format::Float),
            "double" | "d" => Some(Format::Double),
            "bfloat16" | "bf16" => Some(Format::BFloat16),
            _ => None,
        }
    }
}

/// Everything in a matrix header besides the data.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// Free lines in order: the commands that made the file and other
    /// `KEY= value` lines this crate does not interpret (LATLONG, CAPDATE...).
    pub lines: Vec<String>,
    /// NROWS, if the header states it.
    pub rows: Option<usize>,
    /// NCOLS, if the header states it.
    pub cols: Option<usize>,
    /// NCOMP (Radiance's default is 3).
    pub ncomp: Option<usize>,
    /// FORMAT, if stated.
    pub format: Option<Format>,
    /// Byte order of binary data (`true` for big-endian); native if absent.
    pub big_endian: Option<bool>,
}

impl Header {
    /// A header holding one command line (`program arg arg ...`).
    pub fn with_command(command: impl Into<String>) -> Self {
        Header {
            lines: vec![command.into()],
            ..Header::default()
        }
    }

    /// The value of a free `KEY=` line, e.g. `LATLONG`.
    pub fn value(&self, key: &str) -> Option<&str> {
        self.lines.iter().find_map(|l| {
            l.strip_prefix(key)
                .and_then(|r| r.strip_prefix('='))
                .map(str::trim)
        })
    }
}

/// Reads a matrix file. Errors name the file and, for ascii data, the line.
///
/// The header's dimensions are checked against the file's length before
/// anything is allocated: binary data must be exactly `NROWS x NCOLS x
/// NCOMP` values long, ascii data at least one character a value plus a
/// separator between values ([`ErrorKind::Size`] otherwise), so that a
/// header claiming a trillion rows is an error, not a petabyte allocation.
pub fn read(path: impl AsRef<Path>) -> Result<(Matrix, Header), MatrixError> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|e| MatrixError::from(e).in_file(path))?;
    // Only a regular file's length is the length of its data (not a pipe's).
    let len = file
        .metadata()
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len());
    read_impl(BufReader::with_capacity(1 << 20, file), len).map_err(|e| e.in_file(path))
}

/// Reads only the header of a matrix file, checking its dimensions against
/// the file's length as [`read`] does (binary data exactly `NROWS x NCOLS
/// x NCOMP` values long): a cheap test that a file is whole before it is
/// read in full later.
pub fn read_header_of(path: impl AsRef<Path>) -> Result<Header, MatrixError> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|e| MatrixError::from(e).in_file(path))?;
    let len = file
        .metadata()
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len());
    let mut r = BufReader::with_capacity(1 << 16, file);
    let (header, _, header_bytes) = read_header(&mut r).map_err(|e| e.in_file(path))?;
    let ncomp = header.ncomp.unwrap_or(3);
    let format = header.format.unwrap_or(Format::Ascii);
    let available = len.map(|l| l.saturating_sub(header_bytes));
    claimed_values(&header, ncomp.max(1), format, available).map_err(|e| e.in_file(path))?;
    Ok(header)
}

/// Reads a matrix from any buffered source (standard input, memory).
///
/// The length of such a source is not known up front: memory grows with
/// the data actually read, never with what the header claims.
pub fn read_from(r: impl BufRead) -> Result<(Matrix, Header), MatrixError> {
    read_impl(r, None)
}

/// `len`: the whole source's length in bytes, where known.
fn read_impl(mut r: impl BufRead, len: Option<u64>) -> Result<(Matrix, Header), MatrixError> {
    let (header, header_lines, header_bytes) = read_header(&mut r)?;
    let ncomp = header.ncomp.unwrap_or(3);
    if ncomp == 0 {
        return Err(MatrixError::new(ErrorKind::Header("NCOMP=0".into())));
    }
    let format = header.format.unwrap_or(Format::Ascii);
    let available = len.map(|l| l.saturating_sub(header_bytes));
    let claimed = claimed_values(&header, ncomp, format, available)?;
    let verified = available.is_some();
    let values = match format {
        Format::Ascii => read_ascii(&mut r, &header, header_lines, ncomp, claimed, verified)?,
        Format::Float | Format::Double | Format::BFloat16 => {
            read_binary(&mut r, &header, format, ncomp, claimed, verified)?
        }
    };
    let (rows, cols) = dimensions(&header, values.len(), ncomp, claimed)?;
    let m = Matrix::from_vec(rows, cols, ncomp, values)?;
    Ok((m, header))
}

/// The number of values the header's NROWS and NCOLS claim (`None` when
/// one is missing and is inferred from the data), checked for overflow
/// and, where the data's length `available` is known, against it.
fn claimed_values(
    h: &Header,
    ncomp: usize,
    format: Format,
    available: Option<u64>,
) -> Result<Option<usize>, MatrixError> {
    let (Some(rows), Some(cols)) = (h.rows, h.cols) else {
        return Ok(None);
    };
    let err = |needed: Option<u64>| {
        MatrixError::new(ErrorKind::Size(Box::new(SizeMismatch {
            rows,
            cols,
            ncomp,
            format,
            needed,
            available,
        })))
    };
    let n = rows
        .checked_mul(cols)
        .and_then(|x| x.checked_mul(ncomp))
        .ok_or_else(|| err(None))?;
    let n64 = u64::try_from(n).map_err(|_| err(None))?;
    let needed = match format {
        // n numbers of at least one character, n - 1 separators
        Format::Ascii => n64.saturating_mul(2).saturating_sub(1),
        Format::Float => n64.checked_mul(4).ok_or_else(|| err(None))?,
        Format::Double => n64.checked_mul(8).ok_or_else(|| err(None))?,
        Format::BFloat16 => n64.checked_mul(2).ok_or_else(|| err(None))?,
    };
    // the bytes must be addressable here as well
    if usize::try_from(needed).is_err() || n.checked_mul(8).is_none() {
        return Err(err(None));
    }
    if let Some(a) = available {
        let wrong = match format {
            Format::Ascii => needed > a,
            Format::Float | Format::Double | Format::BFloat16 => needed != a,
        };
        if wrong {
            return Err(err(Some(needed)));
        }
    }
    Ok(Some(n))
}

fn header_err(msg: impl Into<String>, line: usize) -> MatrixError {
    MatrixError::new(ErrorKind::Header(msg.into())).at_line(line)
}

/// The longest header line read (commands can be long, but a "line" of a
/// megabyte is binary data, not a header).
const MAX_HEADER_LINE: u64 = 1 << 20;

/// Reads header lines up to the blank line; returns the header, the number
/// of lines it took (so ascii errors can give file line numbers) and the
/// number of bytes it took (so that the data's length is known).
fn read_header(r: &mut impl BufRead) -> Result<(Header, usize, u64), MatrixError> {
    let mut h = Header::default();
    let mut raw = Vec::new();
    let mut n = 0;
    let mut bytes = 0u64;
    let no_blank_line = |n: usize, why: &str| {
        header_err(
            format!(
                "this is no header line ({why}): the header must end with an empty line \
                 before the data (is the blank line after the header missing?)"
            ),
            n,
        )
    };
    loop {
        raw.clear();
        let got = r
            .by_ref()
            .take(MAX_HEADER_LINE)
            .read_until(b'\n', &mut raw)?;
        if got == 0 {
            return Err(header_err(
                "the file ends inside the header (no blank line)",
                n,
            ));
        }
        n += 1;
        bytes += got as u64;
        if raw.last() != Some(&b'\n') && got as u64 == MAX_HEADER_LINE {
            return Err(no_blank_line(n, "over a megabyte without a line end"));
        }
        let Ok(line) = std::str::from_utf8(&raw) else {
            if n == 1 {
                return Err(header_err(
                    "not a Radiance matrix file: the first line is not \"#?RADIANCE\"",
                    1,
                ));
            }
            return Err(no_blank_line(n, "binary data, not text"));
        };
        let l = line.trim_end_matches(['\n', '\r']);
        if n == 1 {
            if l != "#?RADIANCE" {
                return Err(header_err(
                    format!("not a Radiance matrix file: first line is {l:?}, not \"#?RADIANCE\""),
                    1,
                ));
            }
            continue;
        }
        if l.is_empty() {
            break;
        }
        if l.contains('\0') {
            return Err(no_blank_line(n, "a NUL byte, not text"));
        }
        let parse_count = |v: &str, key: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| header_err(format!("{key}={v:?} is not a count"), n))
        };
        if let Some(v) = l.strip_prefix("NROWS=") {
            h.rows = Some(parse_count(v, "NROWS")?);
        } else if let Some(v) = l.strip_prefix("NCOLS=") {
            h.cols = Some(parse_count(v, "NCOLS")?);
        } else if let Some(v) = l.strip_prefix("NCOMP=") {
            h.ncomp = Some(parse_count(v, "NCOMP")?);
        } else if let Some(v) = l.strip_prefix("FORMAT=") {
            h.format = Some(Format::from_name(v).ok_or_else(|| {
                MatrixError::new(ErrorKind::UnknownFormat(v.trim().to_string())).at_line(n)
            })?);
        } else if let Some(v) = l.strip_prefix("BigEndian=") {
            h.big_endian = Some(v.trim() != "0");
        } else if let Some(v) = l.strip_prefix("BYTEORDER=") {
            h.big_endian = Some(v.trim().eq_ignore_ascii_case("BigEndian"));
        } else {
            h.lines.push(l.to_string());
        }
    }
    Ok((h, n, bytes))
}

/// Rows and columns from the header and the number of values read
/// (`claimed`: the header's count, when it gives both dimensions).
fn dimensions(
    h: &Header,
    nvalues: usize,
    ncomp: usize,
    claimed: Option<usize>,
) -> Result<(usize, usize), MatrixError> {
    let nelem = nvalues / ncomp;
    let unit = "values";
    let infer = |known: usize, name: &str| -> Result<usize, MatrixError> {
        if known == 0 {
            return Ok(0);
        }
        if !nelem.is_multiple_of(known) || !nvalues.is_multiple_of(ncomp) {
            return Err(MatrixError::new(ErrorKind::Header(format!(
                "{nvalues} values do not fill whole rows of {name}={known} x NCOMP={ncomp}"
            ))));
        }
        Ok(nelem / known)
    };
    match (h.rows, h.cols, claimed) {
        (Some(r), Some(c), Some(expected)) => {
            if nvalues < expected {
                Err(MatrixError::new(ErrorKind::Truncated {
                    expected,
                    found: nvalues,
                    unit,
                }))
            } else if nvalues > expected {
                Err(MatrixError::new(ErrorKind::TrailingData {
                    expected,
                    found: nvalues,
                    unit,
                }))
            } else {
                Ok((r, c))
            }
        }
        (None, Some(c), _) => Ok((infer(c, "NCOLS")?, c)),
        (Some(r), None, _) => Ok((r, infer(r, "NROWS")?)),
        _ => Err(MatrixError::new(ErrorKind::Header(
            "neither NROWS nor NCOLS is given".into(),
        ))),
    }
}

/// Row, column and component of value `index`, where the header's
/// dimensions (or NROWS and the count of values read) tell them.
fn position(
    h: &Header,
    nvalues: usize,
    ncomp: usize,
    index: usize,
) -> Option<(usize, usize, usize)> {
    let cols = h.cols.or_else(|| {
        let nelem = nvalues / ncomp;
        h.rows
            .filter(|&r| r > 0 && nelem.is_multiple_of(r))
            .map(|r| nelem / r)
    })?;
    if cols == 0 {
        return None;
    }
    let e = index / ncomp;
    Some((e / cols, e % cols, index % ncomp))
}

fn non_finite(value: String, index: usize, position: Option<(usize, usize, usize)>) -> MatrixError {
    MatrixError::new(ErrorKind::NonFinite(Box::new(NonFinite {
        value,
        index,
        position,
    })))
}

/// How many values to reserve before reading: the claim where the file's
/// length vouches for it, else a modest start that grows with the data.
fn initial_capacity(claimed: Option<usize>, verified: bool) -> usize {
    match claimed {
        Some(n) if verified => n,
        Some(n) => n.min(1 << 16),
        None => 0,
    }
}

fn read_ascii(
    r: &mut impl BufRead,
    h: &Header,
    header_lines: usize,
    ncomp: usize,
    expected: Option<usize>,
    verified: bool,
) -> Result<Vec<f32>, MatrixError> {
    let mut values = Vec::with_capacity(initial_capacity(expected, verified));
    let mut line = String::new();
    let mut n = header_lines;
    // the first value that is not finite, where its row cannot be told yet
    let mut bad: Option<(String, usize, usize)> = None;
    loop {
        line.clear();
        if r.read_line(&mut line)? == 0 {
            break;
        }
        n += 1;
        for tok in line.split_ascii_whitespace() {
            let v: f64 = tok
                .parse()
                .map_err(|_| MatrixError::new(ErrorKind::BadValue(tok.to_string())).at_line(n))?;
            // 1e39 is a finite double but an infinite f32
            if !(v as f32).is_finite() && bad.is_none() {
                let i = values.len();
                if h.cols.is_some() {
                    return Err(non_finite(tok.to_string(), i, position(h, 0, ncomp, i)).at_line(n));
                }
                bad = Some((tok.to_string(), i, n));
            }
            values.push(v as f32);
        }
        if let Some(e) = expected {
            if values.len() > e {
                return Err(MatrixError::new(ErrorKind::TrailingData {
                    expected: e,
                    found: values.len(),
                    unit: "values",
                })
                .at_line(n));
            }
        }
    }
    if let Some((tok, i, l)) = bad {
        return Err(non_finite(tok, i, position(h, values.len(), ncomp, i)).at_line(l));
    }
    if let Some(e) = expected {
        if values.len() < e {
            return Err(MatrixError::new(ErrorKind::Truncated {
                expected: e,
                found: values.len(),
                unit: "values",
            })
            .at_line(n));
        }
    }
    Ok(values)
}

fn read_binary(
    r: &mut impl Read,
    h: &Header,
    format: Format,
    ncomp: usize,
    claimed: Option<usize>,
    verified: bool,
) -> Result<Vec<f32>, MatrixError> {
    let size = format_size(format) as usize;
    let big = h.big_endian.unwrap_or(cfg!(target_endian = "big"));
    let first_bad = |values: &[f32]| -> Result<(), MatrixError> {
        match values.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(non_finite(
                values[i].to_string(),
                i,
                position(h, values.len(), ncomp, i),
            )),
            None => Ok(()),
        }
    };
    // Native-endian floats of known size are read straight into the
    // values (a sun matrix of a year at MF:6 is 545 MB; no second copy).
    if let (Some(n), 4, true) = (claimed, size, big == cfg!(target_endian = "big")) {
        let total = n * 4;
        let mut values: Vec<f32> = Vec::new();
        let mut got = 0;
        while got < total {
            if got == values.len() * 4 {
                // a verified length is allocated at once; a stream's
                // memory grows with what it actually delivers
                let next = if verified {
                    n
                } else {
                    (values.len() * 2).max(1 << 18).min(n)
                };
                values.resize(next, 0.0);
            }
            let buf: &mut [u8] = bytemuck::cast_slice_mut(&mut values);
            match r.read(&mut buf[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e.into()),
            }
        }
        if got < total {
            return Err(MatrixError::new(ErrorKind::Truncated {
                expected: total,
                found: got,
                unit: "bytes",
            }));
        }
        let mut rest = Vec::new();
        r.read_to_end(&mut rest)?;
        if !rest.is_empty() {
            return Err(MatrixError::new(ErrorKind::TrailingData {
                expected: total,
                found: total + rest.len(),
                unit: "bytes",
            }));
        }
        first_bad(&values)?;
        return Ok(values);
    }
    let mut bytes = Vec::new();
    r.read_to_end(&mut bytes)?;
    // Header numbers are anyone's: products that overflow are refused,
    // not wrapped (NCOMP=7222222222222222222 once made `size * ncomp` wrap).
    let too_large = || {
        MatrixError::dimensions(format!(
            "the header's sizes ({} values of {size} bytes, NCOMP={ncomp}) overflow",
            claimed.map_or("?".to_string(), |n| n.to_string())
        ))
    };
    let unit = size.checked_mul(ncomp).ok_or_else(too_large)?;
    if let Some(n) = claimed {
        let expected = n.checked_mul(size).ok_or_else(too_large)?;
        if bytes.len() < expected {
            return Err(MatrixError::new(ErrorKind::Truncated {
                expected,
                found: bytes.len(),
                unit: "bytes",
            }));
        }
        if bytes.len() > expected {
            return Err(MatrixError::new(ErrorKind::TrailingData {
                expected,
                found: bytes.len(),
                unit: "bytes",
            }));
        }
    } else if !bytes.len().is_multiple_of(unit) {
        return Err(MatrixError::new(ErrorKind::Truncated {
            expected: bytes.len().div_ceil(unit).saturating_mul(unit),
            found: bytes.len(),
            unit: "bytes",
        }));
    }
    let mut values = Vec::with_capacity(bytes.len() / size);
    let mut bad = None;
    for c in bytes.chunks_exact(size) {
        let v = match (size, big) {
            (2, false) => half::bf16::from_le_bytes(c.try_into().unwrap()).to_f64(),
            (2, true) => half::bf16::from_be_bytes(c.try_into().unwrap()).to_f64(),
            (4, false) => f32::from_le_bytes(c.try_into().unwrap()) as f64,
            (4, true) => f32::from_be_bytes(c.try_into().unwrap()) as f64,
            (_, false) => f64::from_le_bytes(c.try_into().unwrap()),
            (_, true) => f64::from_be_bytes(c.try_into().unwrap()),
        };
        // a double beyond f32's range is as infinite as an inf
        if !(v as f32).is_finite() && bad.is_none() {
            bad = Some((v.to_string(), values.len()));
        }
        values.push(v as f32);
    }
    if let Some((v, i)) = bad {
        return Err(non_finite(v, i, position(h, values.len(), ncomp, i)));
    }
    Ok(values)
}

/// Writes `m` to `path` atomically in `format`, with the header's free lines
/// (commands first) followed by the dimensions.
///
/// A value that is not finite is an error naming its row and column, and
/// nothing is written.
pub fn write(
    path: impl AsRef<Path>,
    m: &Matrix,
    header: &Header,
    format: Format,
) -> Result<(), MatrixError> {
    check_finite(m.data(), m.cols(), m.ncomp(), 0).map_err(|e| e.in_file(path.as_ref()))?;
    let mut w = MatrixWriter::create(path, m.rows(), m.cols(), m.ncomp(), header, format)?;
    w.write_rows(m.data())?;
    w.finish()
}

/// Writes `m` to any writer (standard output) in `format`.
///
/// A value that is not finite is an error naming its row and column, and
/// nothing (not even the header) is written.
pub fn write_to(
    out: impl Write,
    m: &Matrix,
    header: &Header,
    format: Format,
) -> Result<(), MatrixError> {
    check_finite(m.data(), m.cols(), m.ncomp(), 0)?;
    let mut w = RowWriter::new(out, m.rows(), m.cols(), m.ncomp(), header, format)?;
    w.write_rows(m.data())?;
    w.finish().map(|_| ())
}

/// Fails on the first value of `values` (whole rows of `cols x ncomp`,
/// the first of them row `first_row`) that is NaN or infinite, naming its
/// row, column and component.
fn check_finite(
    values: &[f32],
    cols: usize,
    ncomp: usize,
    first_row: usize,
) -> Result<(), MatrixError> {
    let Some(i) = values.iter().position(|v| !v.is_finite()) else {
        return Ok(());
    };
    let w = cols * ncomp;
    let position = (w != 0).then(|| (first_row + i / w, (i % w) / ncomp, i % ncomp));
    Err(non_finite(
        values[i].to_string(),
        first_row * w + i,
        position,
    ))
}

/// The header of a `rows x cols x ncomp` matrix in `format`: the free
/// lines, the dimensions, the byte order (binary formats) and the format,
/// ended by the blank line.
fn header_text(header: &Header, rows: usize, cols: usize, ncomp: usize, format: Format) -> String {
    let mut h = String::from("#?RADIANCE\n");
    for l in &header.lines {
        h.push_str(l);
        h.push('\n');
    }
    h.push_str(&format!("NROWS={rows}\nNCOLS={cols}\nNCOMP={ncomp}\n"));
    if format != Format::Ascii {
        h.push_str(if cfg!(target_endian = "big") {
            "BigEndian=1\n"
        } else {
            "BigEndian=0\n"
        });
    }
    h.push_str(&format!("FORMAT={}\n\n", format.header_name()));
    h
}

/// A temporary file beside `path` (same folder, so the rename is atomic),
/// created with the umask's mode.
fn temp_beside(path: &Path) -> Result<tempfile::NamedTempFile, MatrixError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".daylight-").suffix(".tmp");
    #[cfg(unix)]
    {
        // tempfile's default is 0600; a result is a file like any
        // other: 0666 less the process umask, as File::create gives.
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder
        .tempfile_in(&dir)
        .map_err(|e| MatrixError::from(create_error(&dir, e)).in_file(path))
}

/// Renames a complete temporary file over `path`: an existing file is
/// deleted just before (see [`MatrixWriter::finish`]).
fn persist_over(tmp: tempfile::NamedTempFile, path: &Path) -> Result<(), MatrixError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(MatrixError::from(e).in_file(path));
        }
        _ => {}
    }
    tmp.persist(path)
        .map_err(|e| MatrixError::from(e.error).in_file(path))?;
    Ok(())
}

/// A binary matrix file written in rectangular blocks at their known
/// offsets, in any order: the header (its dimensions known up front) is
/// written first, the data follows at a fixed place, so the block of rows
/// `r0..` and columns `c0..` lands at `data + ((r * cols + c) * ncomp) *
/// size` for each of its rows. The file is the one [`write`] makes for the
/// same matrix, byte for byte (Radiance's tools and numpy read it alike).
///
/// Used for the hours x sensors results of a grid computed a block of
/// sensors at a time: each block is a band of columns. Like
/// [`MatrixWriter`] it writes to a temporary file beside the target,
/// renamed by [`BlockWriter::finish`] once every value has been written;
/// dropped before, the temporary file is deleted.
pub struct BlockWriter {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
    rows: usize,
    cols: usize,
    ncomp: usize,
    format: Format,
    data_start: u64,
    written: u64,
    bytes: Vec<u8>,
}

impl BlockWriter {
    /// Starts a `rows x cols x ncomp` matrix file at `path` in a binary
    /// `format` (float or double; ascii has no fixed offsets and is
    /// refused).
    pub fn create(
        path: impl AsRef<Path>,
        rows: usize,
        cols: usize,
        ncomp: usize,
        header: &Header,
        format: Format,
    ) -> Result<Self, MatrixError> {
        let path = path.as_ref().to_path_buf();
        if format == Format::Ascii {
            return Err(MatrixError::dimensions(
                "a block writer writes binary data (float or double), not ascii",
            )
            .in_file(&path));
        }
        let size = format_size(format);
        let total = (rows as u64)
            .checked_mul(cols as u64)
            .and_then(|n| n.checked_mul(ncomp as u64))
            .and_then(|n| n.checked_mul(size))
            .ok_or_else(|| {
                MatrixError::dimensions(format!("{rows} x {cols} x {ncomp} values overflow"))
            })?;
        let mut tmp = temp_beside(&path)?;
        let h = header_text(header, rows, cols, ncomp, format);
        let f = tmp.as_file_mut();
        f.write_all(h.as_bytes())
            .map_err(|e| MatrixError::from(e).in_file(&path))?;
        // The data's whole length up front (sparse until written), so that
        // blocks land at their offsets in any order.
        f.set_len(h.len() as u64 + total)
            .map_err(|e| MatrixError::from(e).in_file(&path))?;
        Ok(BlockWriter {
            tmp,
            path,
            rows,
            cols,
            ncomp,
            format,
            data_start: h.len() as u64,
            written: 0,
            bytes: Vec::new(),
        })
    }

    /// Byte offset of the data (the header's length).
    pub fn data_start(&self) -> u64 {
        self.data_start
    }

    /// Writes the block of rows `first_row ..` and columns `first_col ..
    /// first_col + width`: `values` holds its rows one after the other,
    /// `width * ncomp` values each. A value that is not finite is an error
    /// naming its row and column (of the whole matrix), and nothing of the
    /// block is written.
    pub fn write_block(
        &mut self,
        first_row: usize,
        first_col: usize,
        width: usize,
        values: &[f32],
    ) -> Result<(), MatrixError> {
        let w = width * self.ncomp;
        let nrows = values.len().checked_div(w).unwrap_or(0);
        if w == 0
            || !values.len().is_multiple_of(w)
            || first_row + nrows > self.rows
            || first_col + width > self.cols
        {
            return Err(MatrixError::dimensions(format!(
                "block of {} values at row {first_row}, column {first_col}, {width} wide:                  not whole rows inside the {} x {} matrix",
                values.len(),
                self.rows,
                self.cols
            ))
            .in_file(&self.path));
        }
        for (i, row) in values.chunks_exact(w).enumerate() {
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                let r = first_row + i;
                let c = first_col + j / self.ncomp;
                return Err(non_finite(
                    row[j].to_string(),
                    (r * self.cols + c) * self.ncomp + j % self.ncomp,
                    Some((r, c, j % self.ncomp)),
                )
                .in_file(&self.path));
            }
        }
        if self.format == Format::BFloat16 {
            check_half(values, width, self.ncomp, first_row).map_err(|e| e.in_file(&self.path))?;
        }
        let size = format_size(self.format);
        let path = &self.path;
        let f = self.tmp.as_file_mut();
        for (i, row) in values.chunks_exact(w).enumerate() {
            let at = self.data_start
                + (((first_row + i) * self.cols + first_col) * self.ncomp) as u64 * size;
            let bytes: &[u8] = match self.format {
                Format::Float => bytemuck::cast_slice(row),
                _ => {
                    self.bytes.clear();
                    encode_wide(self.format, row, &mut self.bytes);
                    &self.bytes
                }
            };
            write_at(f, at, bytes).map_err(|e| MatrixError::from(e).in_file(path))?;
        }
        self.written += values.len() as u64;
        Ok(())
    }

    /// Reads row `row` back (every column) into `out`, e.g. to write a
    /// text copy of the finished matrix a row at a time.
    pub fn read_row(&mut self, row: usize, out: &mut Vec<f32>) -> Result<(), MatrixError> {
        use std::io::{Seek, SeekFrom};
        if row >= self.rows {
            return Err(MatrixError::dimensions(format!(
                "row {row} of a {}-row matrix",
                self.rows
            ))
            .in_file(&self.path));
        }
        let n = self.cols * self.ncomp;
        let size = format_size(self.format) as usize;
        self.bytes.resize(n * size, 0);
        let f = self.tmp.as_file_mut();
        let io = |e: std::io::Error| MatrixError::from(e).in_file(&self.path);
        f.seek(SeekFrom::Start(self.data_start + (row * n * size) as u64))
            .map_err(io)?;
        f.read_exact(&mut self.bytes).map_err(io)?;
        out.clear();
        match self.format {
            Format::Float => out.extend(
                self.bytes
                    .chunks_exact(4)
                    .map(|b| f32::from_ne_bytes(b.try_into().expect("4 bytes"))),
            ),
            Format::BFloat16 => out.extend(
                self.bytes
                    .chunks_exact(2)
                    .map(|b| half::bf16::from_ne_bytes(b.try_into().expect("2 bytes")).to_f32()),
            ),
            _ => out.extend(
                self.bytes
                    .chunks_exact(8)
                    .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")) as f32),
            ),
        }
        Ok(())
    }

    /// Completes the file and renames it into place; fails, leaving
    /// nothing, unless every value was written (blocks must not overlap).
    pub fn finish(self) -> Result<(), MatrixError> {
        let total = (self.rows * self.cols * self.ncomp) as u64;
        if self.written != total {
            return Err(MatrixError::dimensions(format!(
                "block writer closed with {} of {total} values written",
                self.written
            ))
            .in_file(&self.path));
        }
        persist_over(self.tmp, &self.path)
    }
}

/// Bytes of one value of a binary format.
fn format_size(format: Format) -> u64 {
    match format {
        Format::Double => 8,
        Format::BFloat16 => 2,
        _ => 4,
    }
}

/// Appends `values` to `out` as native-endian doubles or half floats.
fn encode_wide(format: Format, values: &[f32], out: &mut Vec<u8>) {
    match format {
        Format::BFloat16 => out.extend(
            values
                .iter()
                .flat_map(|v| half::bf16::from_f32(*v).to_ne_bytes()),
        ),
        _ => out.extend(values.iter().flat_map(|v| (*v as f64).to_ne_bytes())),
    }
}

/// The first value of `values` that bfloat16 cannot hold (rounding to
/// infinity: within 2^-8 of f32's largest), as [`check_finite`] reports
/// a non-finite one.
fn check_half(
    values: &[f32],
    cols: usize,
    ncomp: usize,
    first_row: usize,
) -> Result<(), MatrixError> {
    let Some(i) = values
        .iter()
        .position(|v| !half::bf16::from_f32(*v).is_finite())
    else {
        return Ok(());
    };
    let w = cols * ncomp;
    let position = (w != 0).then(|| (first_row + i / w, (i % w) / ncomp, i % ncomp));
    Err(non_finite(
        format!("{} (beyond bfloat16's range)", values[i]),
        first_row * w + i,
        position,
    ))
}

/// Writes `bytes` at byte `at` of `f`.
fn write_at(f: &mut File, at: u64, bytes: &[u8]) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileExt;
        f.write_all_at(bytes, at)
    }
    #[cfg(not(unix))]
    {
        use std::io::{Seek, SeekFrom};
        f.seek(SeekFrom::Start(at))?;
        f.write_all(bytes)
    }
}

/// A streaming writer of a matrix given row by row, to any `Write`.
///
/// The header is written first (the dimensions are known up front), then
/// each call appends whole rows. Used directly for standard output, and
/// inside [`MatrixWriter`] for files.
///
/// Values that are not finite are refused ([`ErrorKind::NonFinite`], with
/// their row and column) before any of the rows of that call is written;
/// rows of earlier calls are already out on a stream (a [`MatrixWriter`]
/// deletes its temporary file instead).
pub struct RowWriter<W: Write> {
    out: BufWriter<W>,
    cols: usize,
    ncomp: usize,
    format: Format,
    rows_left: usize,
    rows_done: usize,
    text: String,
    bytes: Vec<u8>,
}

impl<W: Write> RowWriter<W> {
    /// Writes the header and prepares for `rows` rows.
    pub fn new(
        out: W,
        rows: usize,
        cols: usize,
        ncomp: usize,
        header: &Header,
        format: Format,
    ) -> Result<Self, MatrixError> {
        let mut out = BufWriter::with_capacity(1 << 20, out);
        out.write_all(header_text(header, rows, cols, ncomp, format).as_bytes())?;
        Ok(RowWriter {
            out,
            cols,
            ncomp,
            format,
            rows_left: rows,
            rows_done: 0,
            text: String::new(),
            bytes: Vec::new(),
        })
    }

    /// Appends whole rows (`k * cols * ncomp` values).
    pub fn write_rows(&mut self, values: &[f32]) -> Result<(), MatrixError> {
        let w = self.cols * self.ncomp;
        let nrows = values.len().checked_div(w).unwrap_or(0);
        if w != 0 && (!values.len().is_multiple_of(w) || nrows > self.rows_left) {
            return Err(MatrixError::dimensions(format!(
                "writer got {} values, not whole rows of {w} within the {} rows left",
                values.len(),
                self.rows_left
            )));
        }
        check_finite(values, self.cols, self.ncomp, self.rows_done)?;
        if self.format == Format::BFloat16 {
            check_half(values, self.cols, self.ncomp, self.rows_done)?;
        }
        self.rows_left -= nrows;
        self.rows_done += nrows;
        match self.format {
            // Binary data is written whole (a `write_all` per value costs
            // more than the product itself), native-endian as the header's
            // BigEndian line says.
            Format::Float => self.out.write_all(bytemuck::cast_slice(values))?,
            Format::Double | Format::BFloat16 => {
                self.bytes.clear();
                encode_wide(self.format, values, &mut self.bytes);
                self.out.write_all(&self.bytes)?;
            }
            Format::Ascii => {
                // dctimestep's layout: "%e %e %e" per element, tabs between
                // elements, a row per line.
                for row in values.chunks_exact(w.max(1)) {
                    self.text.clear();
                    for (e, el) in row.chunks_exact(self.ncomp).enumerate() {
                        if e > 0 {
                            self.text.push('\t');
                        }
                        for (k, v) in el.iter().enumerate() {
                            if k > 0 {
                                self.text.push(' ');
                            }
                            push_c_exp(&mut self.text, *v as f64);
                        }
                    }
                    self.text.push('\n');
                    self.out.write_all(self.text.as_bytes())?;
                }
            }
        }
        Ok(())
    }

    /// Flushes; fails if fewer rows were written than announced.
    pub fn finish(mut self) -> Result<W, MatrixError> {
        if self.rows_left != 0 {
            return Err(MatrixError::dimensions(format!(
                "writer closed with {} rows missing",
                self.rows_left
            )));
        }
        self.out.flush()?;
        self.out
            .into_inner()
            .map_err(|e| MatrixError::from(e.into_error()))
    }
}

/// A streaming, atomic writer of a matrix file: rows go to a temporary file
/// beside the target, renamed over it by [`MatrixWriter::finish`]. Dropped
/// unfinished (an error, a panic), the temporary file is deleted.
///
/// Formatting and the write calls run on a thread of their own, so that a
/// product computing its next band is not kept waiting by the file: bands
/// travel over a channel of two, in buffers that are sent back for reuse.
pub struct MatrixWriter {
    to_writer: Option<std::sync::mpsc::SyncSender<Vec<f32>>>,
    spare: std::sync::mpsc::Receiver<Vec<f32>>,
    thread: Option<std::thread::JoinHandle<Result<tempfile::NamedTempFile, MatrixError>>>,
    path: PathBuf,
}

impl MatrixWriter {
    /// Starts writing a `rows x cols x ncomp` matrix to `path`.
    pub fn create(
        path: impl AsRef<Path>,
        rows: usize,
        cols: usize,
        ncomp: usize,
        header: &Header,
        format: Format,
    ) -> Result<Self, MatrixError> {
        let path = path.as_ref().to_path_buf();
        let tmp = temp_beside(&path)?;
        let mut inner =
            RowWriter::new(tmp, rows, cols, ncomp, header, format).map_err(|e| e.in_file(&path))?;
        let (to_writer, bands) = std::sync::mpsc::sync_channel::<Vec<f32>>(2);
        let (give_back, spare) = std::sync::mpsc::channel::<Vec<f32>>();
        let thread = std::thread::Builder::new()
            .name("matrix writer".into())
            .spawn(move || {
                for band in bands {
                    inner.write_rows(&band)?;
                    let _ = give_back.send(band);
                }
                inner.finish()
            })
            .map_err(|e| MatrixError::from(e).in_file(&path))?;
        Ok(MatrixWriter {
            to_writer: Some(to_writer),
            spare,
            thread: Some(thread),
            path,
        })
    }

    /// Appends whole rows.
    pub fn write_rows(&mut self, values: &[f32]) -> Result<(), MatrixError> {
        let mut buf = self.spare.try_recv().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(values);
        let sent = self.to_writer.as_ref().is_some_and(|t| t.send(buf).is_ok());
        if !sent {
            // The writer thread stopped: its error says why.
            return Err(self.join().err().unwrap_or_else(|| {
                MatrixError::backend("the matrix writer stopped").in_file(&self.path)
            }));
        }
        Ok(())
    }

    fn join(&mut self) -> Result<tempfile::NamedTempFile, MatrixError> {
        self.to_writer = None; // closing the channel ends the thread's loop
        let thread = self
            .thread
            .take()
            .ok_or_else(|| MatrixError::backend("the matrix writer already ended"))?;
        match thread.join() {
            Ok(r) => r.map_err(|e| e.in_file(&self.path)),
            Err(_) => Err(MatrixError::backend("the matrix writer panicked").in_file(&self.path)),
        }
    }

    /// Completes the file and renames it into place.
    ///
    /// An existing file of that name is deleted just before the rename
    /// rather than renamed over: on ext4 (auto_da_alloc) a rename that
    /// replaces a file makes the renaming process start writing the new
    /// file's blocks out, 0.1 to 0.3 s of system time for a 105 MB result
    /// (benches/results/timestep.md). Readers may find no file for that
    /// moment, never a partial one.
    pub fn finish(mut self) -> Result<(), MatrixError> {
        let tmp = self.join()?;
        persist_over(tmp, &self.path)
    }
}

/// The error of creating the temporary file in `dir`, worded for the
/// target (tempfile's own text names the temporary file's random name).
fn create_error(dir: &Path, e: std::io::Error) -> std::io::Error {
    let text = e.to_string();
    let os = text
        .split_once(" at path ")
        .map_or(text.as_str(), |(a, _)| a);
    std::io::Error::new(
        e.kind(),
        format!("cannot create a file in {}: {os}", dir.display()),
    )
}

impl Drop for MatrixWriter {
    fn drop(&mut self) {
        // Unfinished: stop the thread; the temporary file it owned is
        // deleted when it is dropped with the thread's result.
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// Appends `v` as C's `%.6e` does (`1.234560e+02`), the text Radiance
/// writes; `inf`, `-inf` and `nan` as glibc prints them (the matrix
/// writers refuse such values before they get here).
pub fn push_c_exp(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    if !v.is_finite() {
        s.push_str(match (v.is_nan(), v.is_sign_negative()) {
            (true, false) => "nan",
            (true, true) => "-nan",
            (false, false) => "inf",
            (false, true) => "-inf",
        });
        return;
    }
    let t = format!("{v:.6e}");
    let Some((mant, exp)) = t.split_once('e') else {
        s.push_str(&t);
        return;
    };
    let exp: i32 = exp.parse().unwrap_or(0);
    let sign = if exp < 0 { '-' } else { '+' };
    let _ = write!(s, "{mant}e{sign}{:02}", exp.abs());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(Matrix, Header), MatrixError> {
        read_from(text.as_bytes())
    }

    #[test]
    fn block_writes_in_any_order_make_the_file_write_makes() {
        // A 5 x 7 RGB matrix written as two bands of columns (the second
        // first) and the first band in two pieces of rows, against `write`.
        let m = Matrix::from_fn::<3>(5, 7, |r, c| {
            [r as f32 * 10.0 + c as f32, -(c as f32), 0.5 * r as f32]
        });
        let dir = tempfile::tempdir().unwrap();
        let header = Header::with_command("test blocks");
        for format in [Format::Float, Format::Double] {
            let whole = dir.path().join("whole.mtx");
            write(&whole, &m, &header, format).unwrap();
            let blocks = dir
                .path()
                .join(format!("blocks-{}.mtx", format.header_name()));
            let mut w = BlockWriter::create(&blocks, 5, 7, 3, &header, format).unwrap();
            let mr = &m;
            let block = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| -> Vec<f32> {
                let mut v = Vec::new();
                for r in rows {
                    for c in cols.clone() {
                        v.extend_from_slice(mr.element(r, c));
                    }
                }
                v
            };
            w.write_block(0, 4, 3, &block(0..5, 4..7)).unwrap();
            w.write_block(2, 0, 4, &block(2..5, 0..4)).unwrap();
            w.write_block(0, 0, 4, &block(0..2, 0..4)).unwrap();
            let mut row = Vec::new();
            w.read_row(3, &mut row).unwrap();
            assert_eq!(row, m.row(3));
            assert!(!blocks.exists(), "renamed only when finished");
            w.finish().unwrap();
            assert_eq!(
                std::fs::read(&whole).unwrap(),
                std::fs::read(&blocks).unwrap()
            );
        }
    }

    #[test]
    fn a_block_writer_refuses_non_finite_values_and_unwritten_blocks() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("b.mtx");
        let h = Header::default();
        let mut w = BlockWriter::create(&path, 2, 3, 1, &h, Format::Float).unwrap();
        let e = w.write_block(1, 1, 2, &[1.0, f32::NAN]).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ErrorKind::NonFinite(ref b) if b.position == Some((1, 2, 0))
            ),
            "{e}"
        );
        w.write_block(0, 0, 3, &[1.0, 2.0, 3.0]).unwrap();
        // A block outside the matrix.
        assert!(w.write_block(1, 2, 2, &[1.0, 2.0]).is_err());
        let e = w.finish().unwrap_err();
        assert!(e.to_string().contains("3 of 6 values"), "{e}");
        assert!(!path.exists());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "no temporary left"
        );
        assert!(BlockWriter::create(&path, 1, 1, 1, &h, Format::Ascii).is_err());
    }

    #[test]
    fn bfloat16_round_trips_to_its_precision_and_refuses_what_does_not_fit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.mtx");
        // Sun coefficients are tiny (1e-9 here): bfloat16 keeps their
        // relative precision, and the integer indices exactly.
        let m = Matrix::from_fn::<3>(3, 4, |r, c| {
            [
                (r * 4 + c) as f32 * 0.1234567,
                1e-9 / (1.0 + c as f32),
                -(r as f32) * 17.0 - c as f32,
            ]
        });
        write(&path, &m, &Header::with_command("x"), Format::BFloat16).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("FORMAT=bfloat16\n"), "{text}");
        let (back, h) = read(&path).unwrap();
        assert_eq!(h.format, Some(Format::BFloat16));
        for (a, b) in m.data().iter().zip(back.data()) {
            // 8 significant bits, rounded to nearest: at most 2^-8.
            assert!(
                (a - b).abs() <= a.abs() * 2f32.powi(-8),
                "{a} read back as {b}"
            );
        }
        for r in 0..3 {
            for c in 0..4 {
                assert_eq!(
                    back.element(r, c)[2],
                    m.element(r, c)[2],
                    "integers are exact"
                );
            }
        }
        // The same values through the block writer, the same bytes.
        let blocks = dir.path().join("hb.mtx");
        let mut w = BlockWriter::create(
            &blocks,
            3,
            4,
            3,
            &Header::with_command("x"),
            Format::BFloat16,
        )
        .unwrap();
        w.write_block(0, 0, 4, m.data()).unwrap();
        let mut row = Vec::new();
        w.read_row(1, &mut row).unwrap();
        assert_eq!(row, back.row(1));
        w.finish().unwrap();
        assert_eq!(std::fs::read(&blocks).unwrap(), bytes);
        let big = Matrix::from_vec(1, 1, 1, vec![f32::MAX]).unwrap();
        let e = write(
            dir.path().join("big.mtx"),
            &big,
            &Header::default(),
            Format::BFloat16,
        )
        .unwrap_err();
        assert!(e.to_string().contains("bfloat16"), "{e}");
    }

    #[test]
    fn a_header_alone_is_read_and_checked_against_the_length() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.mtx");
        let m = Matrix::zeros(4, 2, 3);
        write(&path, &m, &Header::with_command("x"), Format::Float).unwrap();
        let h = read_header_of(&path).unwrap();
        assert_eq!((h.rows, h.cols, h.ncomp), (Some(4), Some(2), Some(3)));
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
        let e = read_header_of(&path).unwrap_err();
        assert!(matches!(e.kind, ErrorKind::Size(_)), "{e}");
    }

    #[test]
    fn c_exponent_format() {
        let mut s = String::new();
        push_c_exp(&mut s, 602.0062);
        s.push(' ');
        push_c_exp(&mut s, 0.0);
        s.push(' ');
        push_c_exp(&mut s, -1.5e-12);
        assert_eq!(s, "6.020062e+02 0.000000e+00 -1.500000e-12");
    }

    #[test]
    fn ascii_roundtrip_and_header_lines() {
        let m = Matrix::from_fn(2, 3, |r, c| [r as f32, c as f32, 0.5]);
        let mut buf = Vec::new();
        write_to(
            &mut buf,
            &m,
            &Header::with_command("test -x"),
            Format::Ascii,
        )
        .unwrap();
        let (back, h) = parse(std::str::from_utf8(&buf).unwrap()).unwrap();
        assert_eq!(back, m);
        assert_eq!(h.lines, vec!["test -x".to_string()]);
    }

    #[test]
    fn binary_roundtrip() {
        let m = Matrix::from_fn(3, 2, |r, c| [r as f32 * 1e7, c as f32 * 1e-6, 1.0]);
        for f in [Format::Float, Format::Double] {
            let mut buf = Vec::new();
            write_to(&mut buf, &m, &Header::default(), f).unwrap();
            assert_eq!(read_from(&buf[..]).unwrap().0, m);
        }
    }

    #[test]
    fn missing_nrows_is_inferred() {
        let (m, _) =
            parse("#?RADIANCE\nNCOLS=2\nNCOMP=3\nFORMAT=ascii\n\n1 2 3 4 5 6\n7 8 9 1 2 3\n")
                .unwrap();
        assert_eq!(m.shape(), "2x2");
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n\n1 nan 3\n").unwrap_err();
        assert_eq!(e.line, Some(6));
        assert!(e.to_string().contains("\"nan\""), "{e}");
        let e = parse("#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=rgbe\n\n").unwrap_err();
        assert!(matches!(e.kind, ErrorKind::UnknownFormat(_)), "{e}");
        assert_eq!(e.line, Some(4));
        let e = parse("#?RADIANCE\nNROWS=2\nNCOLS=1\nFORMAT=ascii\n\n1 2 3\n").unwrap_err();
        assert!(
            matches!(
                e.kind,
                ErrorKind::Truncated {
                    expected: 6,
                    found: 3,
                    ..
                }
            ),
            "{e}"
        );
        let e = parse("#?RADIANCE\nNROWS=1\nNCOLS=1\nFORMAT=ascii\n\n1 2 3\n4 5 6\n").unwrap_err();
        assert!(matches!(e.kind, ErrorKind::TrailingData { .. }), "{e}");
        let e = parse("1 2 3\n").unwrap_err();
        assert!(e.to_string().contains("not a Radiance matrix"), "{e}");
    }

    #[test]
    fn binary_floats_truncated_trailing_and_nan() {
        let head = b"#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nBigEndian=0\nFORMAT=float\n\n".to_vec();
        let mut t = head.clone();
        t.extend_from_slice(&1f32.to_le_bytes());
        assert!(matches!(
            read_from(&t[..]).unwrap_err().kind,
            ErrorKind::Truncated {
                expected: 8,
                found: 4,
                ..
            }
        ));
        t.extend_from_slice(&2f32.to_le_bytes());
        assert_eq!(read_from(&t[..]).unwrap().0.data(), &[1.0, 2.0]);
        t.push(0);
        assert!(matches!(
            read_from(&t[..]).unwrap_err().kind,
            ErrorKind::TrailingData { .. }
        ));
        let mut n = head;
        n.extend_from_slice(&1f32.to_le_bytes());
        n.extend_from_slice(&f32::NAN.to_le_bytes());
        assert!(read_from(&n[..])
            .unwrap_err()
            .to_string()
            .contains("value 1"));
    }

    #[test]
    fn the_file_writer_is_atomic_and_reports_short_writes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.mtx");
        let m = Matrix::from_fn(5, 4, |r, c| [r as f32, c as f32, 1.0]);
        let mut w =
            MatrixWriter::create(&path, 5, 4, 3, &Header::default(), Format::Float).unwrap();
        w.write_rows(&m.data()[..24]).unwrap();
        assert!(!path.exists(), "nothing at the target before finish");
        w.write_rows(&m.data()[24..]).unwrap();
        w.finish().unwrap();
        assert_eq!(read(&path).unwrap().0, m);
        // Too few rows: finish fails and leaves only the earlier file.
        let mut w =
            MatrixWriter::create(&path, 5, 4, 3, &Header::default(), Format::Ascii).unwrap();
        w.write_rows(&m.data()[..12]).unwrap();
        let e = w.finish().unwrap_err().to_string();
        assert!(e.contains("rows missing") && e.contains("m.mtx"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Dropped unfinished: no temporary file stays behind.
        let mut w = MatrixWriter::create(
            dir.path().join("n.mtx"),
            5,
            4,
            3,
            &Header::default(),
            Format::Float,
        )
        .unwrap();
        w.write_rows(&m.data()[..12]).unwrap();
        drop(w);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    /// The text of an error and of every source below it, as anyhow's
    /// `{:#}` prints a chain.
    fn chain(e: &dyn std::error::Error) -> String {
        let mut s = e.to_string();
        let mut cur = e.source();
        while let Some(c) = cur {
            s.push_str(": ");
            s.push_str(&c.to_string());
            cur = c.source();
        }
        s
    }

    #[test]
    fn huge_header_dimensions_are_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        // a trillion rows over 12 bytes of data: every reader used to
        // allocate 12 TB here and abort
        let path = dir.path().join("huge.smx");
        let mut f =
            b"#?RADIANCE\nNROWS=1000000000000\nNCOLS=1\nNCOMP=3\nBigEndian=0\nFORMAT=float\n\n"
                .to_vec();
        f.extend_from_slice(&[0; 12]);
        std::fs::write(&path, &f).unwrap();
        let e = read(&path).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ErrorKind::Size(ref s) if s.rows == 1_000_000_000_000
                    && s.needed == Some(12_000_000_000_000)
                    && s.available == Some(12)
            ),
            "{e}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains("huge.smx") && msg.contains("NROWS=1000000000000"),
            "{msg}"
        );
        // binary data must be exactly as long as the header says
        let short = dir.path().join("short.smx");
        let text = String::from_utf8_lossy(&f).replace("1000000000000", "1");
        std::fs::write(&short, &text.as_bytes()[..text.len() - 1]).unwrap();
        let e = read(&short).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ErrorKind::Size(ref s) if s.needed == Some(12) && s.available == Some(11)
            ),
            "{e}"
        );
        // ascii: at least a character a value and a blank between values
        let ascii = dir.path().join("huge.mtx");
        std::fs::write(
            &ascii,
            "#?RADIANCE\nNROWS=1000000000000\nNCOLS=1000\nFORMAT=ascii\n\n1 2 3\n",
        )
        .unwrap();
        let e = read(&ascii).unwrap_err();
        assert!(matches!(e.kind, ErrorKind::Size(_)), "{e}");
        assert!(e.to_string().contains("huge.mtx"), "{e}");
        // dimensions whose product overflows, from a file and a stream
        let over = "#?RADIANCE\nNROWS=18446744073709551615\nNCOLS=4\nFORMAT=double\n\n";
        std::fs::write(&ascii, over).unwrap();
        for e in [
            read(&ascii).unwrap_err(),
            read_from(over.as_bytes()).unwrap_err(),
        ] {
            assert!(
                matches!(e.kind, ErrorKind::Size(ref s) if s.needed.is_none()),
                "{e}"
            );
            assert!(e.to_string().contains("overflows"), "{e}");
        }
        // a stream's length is unknown: memory grows with what it holds
        let mut s = f.clone();
        s.truncate(s.len() - 12);
        s.extend_from_slice(&1f32.to_le_bytes());
        let e = read_from(&s[..]).unwrap_err();
        assert!(
            matches!(e.kind, ErrorKind::Truncated { found: 4, .. }),
            "{e}"
        );
        let a = "#?RADIANCE\nNROWS=1000000000000\nNCOLS=1\nFORMAT=ascii\n\n1 2 3\n";
        assert!(matches!(
            read_from(a.as_bytes()).unwrap_err().kind,
            ErrorKind::Truncated { found: 3, .. }
        ));
    }

    #[test]
    fn writers_refuse_non_finite_values_and_leave_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Matrix::from_fn(3, 4, |r, c| [r as f32, c as f32, 1.0]);
        m.element_mut(1, 2)[1] = f32::INFINITY;
        for format in [Format::Ascii, Format::Float, Format::Double] {
            // to a stream: not even the header is written
            let mut buf = Vec::new();
            let e = write_to(&mut buf, &m, &Header::default(), format).unwrap_err();
            assert!(
                matches!(
                    e.kind,
                    ErrorKind::NonFinite(ref b) if b.position == Some((1, 2, 1))
                ),
                "{e}"
            );
            assert!(e.to_string().contains("row 1, column 2"), "{e}");
            assert!(buf.is_empty(), "{format:?}: {} bytes written", buf.len());
            // to a file: no file, no temporary file
            let path = dir.path().join("inf.mtx");
            let e = write(&path, &m, &Header::default(), format).unwrap_err();
            assert!(e.to_string().contains("inf.mtx"), "{e}");
            assert!(e.to_string().contains("row 1, column 2"), "{e}");
            // streamed in bands, the bad one second: the file is not made
            let mut w = MatrixWriter::create(&path, 3, 4, 3, &Header::default(), format).unwrap();
            w.write_rows(&m.data()[..12]).unwrap();
            let e = w
                .write_rows(&m.data()[12..])
                .and_then(|()| w.finish())
                .unwrap_err();
            assert!(e.to_string().contains("inf.mtx"), "{e}");
            assert!(e.to_string().contains("row 1, column 2"), "{e}");
            assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        }
        // a row writer refuses the band before writing any of it
        let mut buf = Vec::new();
        let mut w = RowWriter::new(&mut buf, 3, 4, 3, &Header::default(), Format::Ascii).unwrap();
        w.write_rows(&m.data()[..12]).unwrap();
        let e = w.write_rows(&m.data()[12..]).unwrap_err();
        assert!(e.to_string().contains("row 1, column 2"), "{e}");
        // and C's text for the values themselves, no panic
        let mut s = String::new();
        for v in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            push_c_exp(&mut s, v);
            s.push(' ');
        }
        assert_eq!(s, "inf -inf nan ");
    }

    #[test]
    fn readers_refuse_non_finite_values_with_their_place() {
        // 1e39 is a finite double but an infinite f32
        let e = parse("#?RADIANCE\nNROWS=2\nNCOLS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\n3 1e39\n")
            .unwrap_err();
        assert_eq!(e.line, Some(8));
        assert!(
            matches!(
                e.kind,
                ErrorKind::NonFinite(ref b) if b.position == Some((1, 1, 0))
            ),
            "{e}"
        );
        assert!(e.to_string().contains("\"1e39\""), "{e}");
        // NCOLS inferred: the place is known once the data is read
        let e = parse("#?RADIANCE\nNROWS=2\nNCOMP=1\nFORMAT=ascii\n\n1 2\ninf 4\n").unwrap_err();
        assert_eq!(e.line, Some(7));
        assert!(e.to_string().contains("row 1, column 0"), "{e}");
        // doubles beyond f32, in a file: named with its place
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("big.mtx");
        let mut b =
            b"#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nBigEndian=0\nFORMAT=double\n\n".to_vec();
        b.extend_from_slice(&1f64.to_le_bytes());
        b.extend_from_slice(&1e300f64.to_le_bytes());
        std::fs::write(&path, &b).unwrap();
        let e = read(&path).unwrap_err().to_string();
        assert!(
            e.contains("big.mtx") && e.contains("row 0, column 1"),
            "{e}"
        );
    }

    #[test]
    fn binary_header_without_blank_line_says_so() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("noblank.smx");
        let mut b = b"#?RADIANCE\nNROWS=1\nNCOLS=2\nNCOMP=1\nBigEndian=0\nFORMAT=float\n".to_vec();
        b.extend_from_slice(&1.5f32.to_le_bytes());
        b.extend_from_slice(&(-2.7e-12f32).to_le_bytes());
        std::fs::write(&path, &b).unwrap();
        let e = read(&path).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e.kind, ErrorKind::Header(_)), "{msg}");
        assert!(
            msg.contains("noblank.smx") && msg.contains("empty line") && !msg.contains("UTF-8"),
            "{msg}"
        );
        // zeros are valid UTF-8 (NUL bytes): still not a header line
        let mut z = b[..b.len() - 8].to_vec();
        z.extend_from_slice(&[0; 8]);
        let e = read_from(&z[..]).unwrap_err().to_string();
        assert!(e.contains("empty line"), "{e}");
    }

    #[test]
    fn writer_errors_name_the_path_and_say_the_os_error_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing").join("s.smx");
        let m = Matrix::from_fn(1, 1, |_, _| [1.0f32, 2.0, 3.0]);
        let e = write(&path, &m, &Header::default(), Format::Float).unwrap_err();
        let text = chain(&e);
        assert!(text.contains("s.smx"), "{text}");
        assert!(text.contains("missing"), "{text}");
        assert_eq!(text.matches("os error").count(), 1, "{text}");
        assert!(!text.contains(".daylight-"), "{text}");
        // a reader's I/O error too
        let e = read(dir.path().join("none.smx")).unwrap_err();
        let text = chain(&e);
        assert!(text.contains("none.smx"), "{text}");
        assert_eq!(text.matches("os error").count(), 1, "{text}");
    }

    #[cfg(unix)]
    #[test]
    fn matrix_files_get_the_mode_a_plain_file_gets() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let probe = dir.path().join("probe");
        std::fs::File::create(&probe).unwrap();
        let want = std::fs::metadata(&probe).unwrap().permissions().mode() & 0o777;
        let m = Matrix::from_fn(2, 2, |r, c| [r as f32, c as f32, 1.0]);
        for format in [Format::Ascii, Format::Float] {
            let path = dir.path().join(format!("m.{}", format.header_name()));
            write(&path, &m, &Header::default(), format).unwrap();
            let got = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
            assert_eq!(got, want, "{format:?}: {got:o} vs {want:o}");
        }
        // (tempfile alone gives 0600 whatever the umask: under the usual
        // umask 022 this test then sees 0600 against 0644)
    }

    #[test]
    fn big_endian_floats() {
        let mut text =
            b"#?RADIANCE\nNROWS=1\nNCOLS=1\nNCOMP=1\nBigEndian=1\nFORMAT=float\n\n".to_vec();
        text.extend_from_slice(&2.5f32.to_be_bytes());
        assert_eq!(read_from(&text[..]).unwrap().0.data(), &[2.5]);
    }
}
