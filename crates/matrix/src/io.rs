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

use crate::error::{ErrorKind, MatrixError};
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
}

impl Format {
    /// The name used in the `FORMAT=` header line.
    pub fn header_name(self) -> &'static str {
        match self {
            Format::Ascii => "ascii",
            Format::Float => "float",
            Format::Double => "double",
        }
    }

    /// Parses a `FORMAT=` value or a command-line name.
    pub fn from_name(s: &str) -> Option<Format> {
        match s.trim() {
            "ascii" | "a" => Some(Format::Ascii),
            "float" | "f" => Some(Format::Float),
            "double" | "d" => Some(Format::Double),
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
pub fn read(path: impl AsRef<Path>) -> Result<(Matrix, Header), MatrixError> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|e| MatrixError::from(e).in_file(path))?;
    read_from(BufReader::with_capacity(1 << 20, file)).map_err(|e| e.in_file(path))
}

/// Reads a matrix from any buffered source (standard input, memory).
pub fn read_from(mut r: impl BufRead) -> Result<(Matrix, Header), MatrixError> {
    let (header, header_lines) = read_header(&mut r)?;
    let ncomp = header.ncomp.unwrap_or(3);
    if ncomp == 0 {
        return Err(MatrixError::new(ErrorKind::Header("NCOMP=0".into())));
    }
    let format = header.format.unwrap_or(Format::Ascii);
    let values = match format {
        Format::Ascii => read_ascii(&mut r, &header, header_lines, ncomp)?,
        Format::Float | Format::Double => read_binary(&mut r, &header, format, ncomp)?,
    };
    let (rows, cols) = dimensions(&header, values.len(), ncomp, format)?;
    let m = Matrix::from_vec(rows, cols, ncomp, values)?;
    Ok((m, header))
}

fn header_err(msg: impl Into<String>, line: usize) -> MatrixError {
    MatrixError::new(ErrorKind::Header(msg.into())).at_line(line)
}

/// Reads header lines up to the blank line; returns the header and the
/// number of lines it took (so ascii errors can give file line numbers).
fn read_header(r: &mut impl BufRead) -> Result<(Header, usize), MatrixError> {
    let mut h = Header::default();
    let mut line = String::new();
    let mut n = 0;
    loop {
        line.clear();
        if r.read_line(&mut line)? == 0 {
            return Err(header_err(
                "the file ends inside the header (no blank line)",
                n,
            ));
        }
        n += 1;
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
    Ok((h, n))
}

fn dimensions(
    h: &Header,
    nvalues: usize,
    ncomp: usize,
    format: Format,
) -> Result<(usize, usize), MatrixError> {
    let nelem = nvalues / ncomp;
    let unit = "values";
    let infer = |known: usize, name: &str| -> Result<usize, MatrixError> {
        if known == 0 {
            return Ok(0);
        }
        if !nelem.is_multiple_of(known) {
            return Err(MatrixError::new(ErrorKind::Header(format!(
                "{nvalues} values do not fill whole rows of {name}={known} x NCOMP={ncomp}"
            ))));
        }
        Ok(nelem / known)
    };
    let _ = format;
    match (h.rows, h.cols) {
        (Some(r), Some(c)) => {
            let expected = r * c * ncomp;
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
        (None, Some(c)) => Ok((infer(c, "NCOLS")?, c)),
        (Some(r), None) => Ok((r, infer(r, "NROWS")?)),
        (None, None) => Err(MatrixError::new(ErrorKind::Header(
            "neither NROWS nor NCOLS is given".into(),
        ))),
    }
}

fn read_ascii(
    r: &mut impl BufRead,
    h: &Header,
    header_lines: usize,
    ncomp: usize,
) -> Result<Vec<f32>, MatrixError> {
    let expected = match (h.rows, h.cols) {
        (Some(a), Some(b)) => Some(a * b * ncomp),
        _ => None,
    };
    let mut values = Vec::with_capacity(expected.unwrap_or(0));
    let mut line = String::new();
    let mut n = header_lines;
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
            if !v.is_finite() {
                return Err(MatrixError::new(ErrorKind::BadValue(tok.to_string())).at_line(n));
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
) -> Result<Vec<f32>, MatrixError> {
    let size = if format == Format::Float { 4 } else { 8 };
    let big = h.big_endian.unwrap_or(cfg!(target_endian = "big"));
    // Native-endian floats of known size are read straight into the
    // values (a sun matrix of a year at MF:6 is 545 MB; no second copy).
    if let (Some(a), Some(b), 4, true) = (h.rows, h.cols, size, big == cfg!(target_endian = "big"))
    {
        let mut values = vec![0f32; a * b * ncomp];
        let buf: &mut [u8] = bytemuck::cast_slice_mut(&mut values);
        let mut got = 0;
        while got < buf.len() {
            match r.read(&mut buf[got..])? {
                0 => break,
                n => got += n,
            }
        }
        if got < buf.len() {
            return Err(MatrixError::new(ErrorKind::Truncated {
                expected: buf.len(),
                found: got,
                unit: "bytes",
            }));
        }
        let mut rest = Vec::new();
        r.read_to_end(&mut rest)?;
        if !rest.is_empty() {
            return Err(MatrixError::new(ErrorKind::TrailingData {
                expected: buf.len(),
                found: buf.len() + rest.len(),
                unit: "bytes",
            }));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(MatrixError::new(ErrorKind::BadValue(format!(
                "{} (value {i} of the binary data)",
                values[i]
            ))));
        }
        return Ok(values);
    }
    let mut bytes = Vec::new();
    r.read_to_end(&mut bytes)?;
    if let (Some(a), Some(b)) = (h.rows, h.cols) {
        let expected = a * b * ncomp * size;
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
    } else if !bytes.len().is_multiple_of(size * ncomp) {
        return Err(MatrixError::new(ErrorKind::Truncated {
            expected: bytes.len().div_ceil(size * ncomp) * size * ncomp,
            found: bytes.len(),
            unit: "bytes",
        }));
    }
    let mut values = Vec::with_capacity(bytes.len() / size);
    for (i, c) in bytes.chunks_exact(size).enumerate() {
        let v = match (size, big) {
            (4, false) => f32::from_le_bytes(c.try_into().unwrap()) as f64,
            (4, true) => f32::from_be_bytes(c.try_into().unwrap()) as f64,
            (_, false) => f64::from_le_bytes(c.try_into().unwrap()),
            (_, true) => f64::from_be_bytes(c.try_into().unwrap()),
        };
        if !v.is_finite() {
            return Err(MatrixError::new(ErrorKind::BadValue(format!(
                "{v} (value {i} of the binary data)"
            ))));
        }
        values.push(v as f32);
    }
    Ok(values)
}

/// Writes `m` to `path` atomically in `format`, with the header's free lines
/// (commands first) followed by the dimensions.
pub fn write(
    path: impl AsRef<Path>,
    m: &Matrix,
    header: &Header,
    format: Format,
) -> Result<(), MatrixError> {
    let mut w = MatrixWriter::create(path, m.rows(), m.cols(), m.ncomp(), header, format)?;
    w.write_rows(m.data())?;
    w.finish()
}

/// Writes `m` to any writer (standard output) in `format`.
pub fn write_to(
    out: impl Write,
    m: &Matrix,
    header: &Header,
    format: Format,
) -> Result<(), MatrixError> {
    let mut w = RowWriter::new(out, m.rows(), m.cols(), m.ncomp(), header, format)?;
    w.write_rows(m.data())?;
    w.finish().map(|_| ())
}

/// A streaming writer of a matrix given row by row, to any `Write`.
///
/// The header is written first (the dimensions are known up front), then
/// each call appends whole rows. Used directly for standard output, and
/// inside [`MatrixWriter`] for files.
pub struct RowWriter<W: Write> {
    out: BufWriter<W>,
    cols: usize,
    ncomp: usize,
    format: Format,
    rows_left: usize,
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
        out.write_all(h.as_bytes())?;
        Ok(RowWriter {
            out,
            cols,
            ncomp,
            format,
            rows_left: rows,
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
        self.rows_left -= nrows;
        match self.format {
            // Binary data is written whole (a `write_all` per value costs
            // more than the product itself), native-endian as the header's
            // BigEndian line says.
            Format::Float => self.out.write_all(bytemuck::cast_slice(values))?,
            Format::Double => {
                self.bytes.clear();
                self.bytes
                    .extend(values.iter().flat_map(|v| (*v as f64).to_ne_bytes()));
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
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".daylight-")
            .suffix(".tmp")
            .tempfile_in(&dir)
            .map_err(|e| MatrixError::from(e).in_file(&path))?;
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
        match std::fs::remove_file(&self.path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(MatrixError::from(e).in_file(&self.path));
            }
            _ => {}
        }
        tmp.persist(&self.path)
            .map_err(|e| MatrixError::from(e.error).in_file(&self.path))?;
        Ok(())
    }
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

/// Appends `v` as C's `%.6e` does (`1.234560e+02`), the text Radiance writes.
pub fn push_c_exp(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    let t = format!("{v:.6e}");
    let (mant, exp) = t.split_once('e').expect("{:e} always has an exponent");
    let exp: i32 = exp.parse().expect("exponent is an integer");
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

    #[test]
    fn big_endian_floats() {
        let mut text =
            b"#?RADIANCE\nNROWS=1\nNCOLS=1\nNCOMP=1\nBigEndian=1\nFORMAT=float\n\n".to_vec();
        text.extend_from_slice(&2.5f32.to_be_bytes());
        assert_eq!(read_from(&text[..]).unwrap().0.data(), &[2.5]);
    }
}
