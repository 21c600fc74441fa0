//! gendaymtx's output: the header, and the data as ascii (`%.3g`), float or double.
//!
//! The ascii layout differs from dctimestep's: one element per line,
//! `"%.3g %.3g %.3g"`, rows (patches) separated by a blank line when there
//! is more than one column. `%.3g` is reproduced exactly (C's rounding of
//! the exact binary value, ties to even) by a fast path that falls back to
//! Rust's exact formatter near ties, so output matches Radiance byte for
//! byte.

/// Output encoding of a sky matrix.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OutputFormat {
    /// Text, `%.3g` per component (gendaymtx's default).
    #[default]
    Ascii,
    /// Native 32-bit floats.
    Float,
    /// Native 64-bit doubles.
    Double,
}

impl OutputFormat {
    /// The `FORMAT=` name.
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::Ascii => "ascii",
            OutputFormat::Float => "float",
            OutputFormat::Double => "double",
        }
    }
}

/// Appends C's `printf("%.3g", v)` of `v` (promoted to double) to `out`.
pub fn push_g3(out: &mut Vec<u8>, v: f32) {
    let x = v as f64;
    if x.is_nan() {
        out.extend_from_slice(if x.is_sign_negative() {
            b"-nan"
        } else {
            b"nan"
        });
        return;
    }
    if x.is_sign_negative() {
        out.push(b'-');
    }
    let x = x.abs();
    if x.is_infinite() {
        out.extend_from_slice(b"inf");
        return;
    }
    if x == 0. {
        out.push(b'0');
        return;
    }
    let (n, e) = digits3(x);
    assemble(out, n, e);
}

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Three significant digits `n` (100..=999) and decimal exponent `e` of `x > 0`,
/// correctly rounded (ties to even on the exact binary value).
fn digits3(x: f64) -> (u32, i32) {
    // a first guess from the binary exponent (off by at most one; the loop corrects it)
    let e2 = ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut e = (e2 as f64 * std::f64::consts::LOG10_2).floor() as i32;
    if (-19..=19).contains(&e) {
        for _ in 0..4 {
            let k = 2 - e;
            let m = if k >= 0 {
                x * POW10[k as usize]
            } else {
                x / POW10[(-k) as usize]
            };
            if m < 100. {
                e -= 1;
                continue;
            }
            if m >= 1000. {
                e += 1;
                continue;
            }
            let f = m - m.floor();
            if (f - 0.5).abs() < 1e-7 || !(100.000001..=999.99999).contains(&m) {
                break; // near a tie or a decade edge: exact path
            }
            let mut n = m.round() as u32;
            if n == 1000 {
                n = 100;
                e += 1;
            }
            return (n, e);
        }
    }
    exact_digits3(x)
}

fn exact_digits3(x: f64) -> (u32, i32) {
    let s = format!("{x:.2e}");
    let (mant, exp) = s.split_once('e').expect("exponent");
    let n: u32 = mant.replace('.', "").parse().expect("digits");
    (n, exp.parse().expect("exponent"))
}

fn assemble(out: &mut Vec<u8>, n: u32, e: i32) {
    let d = [
        b'0' + (n / 100) as u8,
        b'0' + (n / 10 % 10) as u8,
        b'0' + (n % 10) as u8,
    ];
    if !(-4..3).contains(&e) {
        out.push(d[0]);
        let frac: &[u8] = if d[2] != b'0' {
            &d[1..3]
        } else if d[1] != b'0' {
            &d[1..2]
        } else {
            &[]
        };
        if !frac.is_empty() {
            out.push(b'.');
            out.extend_from_slice(frac);
        }
        out.push(b'e');
        out.push(if e < 0 { b'-' } else { b'+' });
        let a = e.unsigned_abs();
        if a < 10 {
            out.push(b'0');
        }
        out.extend_from_slice(a.to_string().as_bytes());
        return;
    }
    // fixed notation with 2 - e decimals, trailing zeros stripped
    let mut s: Vec<u8> = Vec::with_capacity(8);
    if e >= 0 {
        let int_len = (e + 1) as usize;
        s.extend_from_slice(&d[..int_len]);
        s.push(b'.');
        s.extend_from_slice(&d[int_len..]);
    } else {
        s.extend_from_slice(b"0.");
        s.extend(std::iter::repeat_n(b'0', (-e - 1) as usize));
        s.extend_from_slice(&d);
    }
    while s.last() == Some(&b'0') {
        s.pop();
    }
    if s.last() == Some(&b'.') {
        s.pop();
    }
    out.extend_from_slice(&s);
}

/// The header gendaymtx writes (`#?RADIANCE`, the command, `LATLONG=`,
/// dimensions, byte order for binary data, `FORMAT=` padded with spaces so
/// that binary data starts at a multiple of its element size, a blank line).
pub fn header(
    command: &str,
    latitude: f64,
    longitude_east: f64,
    rows: usize,
    cols: usize,
    format: OutputFormat,
) -> String {
    let mut h = String::from("#?RADIANCE\n");
    if !command.is_empty() {
        h.push_str(command);
        h.push('\n');
    }
    h.push_str(&format!("LATLONG= {latitude:.8} {longitude_east:.8}\n"));
    h.push_str(&format!("NROWS={rows}\nNCOLS={cols}\nNCOMP=3\n"));
    if format != OutputFormat::Ascii {
        h.push_str(if cfg!(target_endian = "big") {
            "BigEndian=1\n"
        } else {
            "BigEndian=0\n"
        });
    }
    h.push_str(&format!("FORMAT={}", format.name()));
    // like Radiance, pad binary headers so the data starts aligned to its element size
    let align = match format {
        OutputFormat::Ascii => 1,
        OutputFormat::Float => 4,
        OutputFormat::Double => 8,
    };
    while (h.len() + 2) % align != 0 {
        h.push(' ');
    }
    h.push_str("\n\n");
    h
}

/// Appends `rows` rows of `cols` RGB elements (`values`, row-major) to
/// `out` in `format`: for ascii one element a line and a blank line after
/// each row when `cols > 1`, as gendaymtx prints; native-endian binary otherwise.
pub fn render_rows(values: &[f32], cols: usize, format: OutputFormat, out: &mut Vec<u8>) {
    match format {
        OutputFormat::Ascii => {
            for row in values.chunks(cols.max(1) * 3) {
                for c in row.chunks_exact(3) {
                    push_g3(out, c[0]);
                    out.push(b' ');
                    push_g3(out, c[1]);
                    out.push(b' ');
                    push_g3(out, c[2]);
                    out.push(b'\n');
                }
                if cols > 1 {
                    out.push(b'\n');
                }
            }
        }
        OutputFormat::Float => out.extend_from_slice(bytemuck::cast_slice(values)),
        OutputFormat::Double => {
            let start = out.len();
            out.resize(start + values.len() * 8, 0);
            for (d, v) in out[start..].chunks_exact_mut(8).zip(values) {
                d.copy_from_slice(&(*v as f64).to_ne_bytes());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(v: f32) -> String {
        let mut b = Vec::new();
        push_g3(&mut b, v);
        String::from_utf8(b).unwrap()
    }

    #[test]
    fn matches_c_printf() {
        // expected strings are what glibc's printf("%.3g", (double)v) prints
        let cases: [(f32, &str); 16] = [
            (0., "0"),
            (1., "1"),
            (2.31, "2.31"),
            (0.768, "0.768"),
            (17.7, "17.7"),
            (124., "124"),
            (1234., "1.23e+03"),
            (99950., "1e+05"),
            (0.0001234, "0.000123"),
            (0.00001234, "1.23e-05"),
            (1.125, "1.12"),
            (0.125, "0.125"),
            (999.6, "1e+03"),
            (1.5e7, "1.5e+07"),
            (-2.5, "-2.5"),
            (0.1, "0.1"),
        ];
        for (v, s) in cases {
            assert_eq!(g(v), s, "{v}");
        }
    }

    #[test]
    fn binary_headers_are_padded_like_radiance() {
        // lengths and padding as gendaymtx 6.0a writes them
        for (cmd, fmt, pad) in [
            ("gendaymtx -of test.wea", OutputFormat::Float, 2),
            ("gendaymtx -of -m 1 test.wea", OutputFormat::Float, 1),
            ("gendaymtx -od test.wea", OutputFormat::Double, 5),
        ] {
            let h = header(cmd, 37.42, -122.05, 146, 56, fmt);
            assert_eq!(h.len() % if fmt == OutputFormat::Float { 4 } else { 8 }, 0);
            let tail = format!("{}{}\n\n", fmt.name(), " ".repeat(pad));
            assert!(h.ends_with(&tail), "{h:?}");
        }
        assert!(header("x", 0., 0., 1, 1, OutputFormat::Ascii).ends_with("FORMAT=ascii\n\n"));
    }

    #[test]
    fn fast_path_agrees_with_exact_formatter() {
        let mut x: u32 = 12345;
        for _ in 0..200_000 {
            x = x.wrapping_mul(1664525).wrapping_add(1013904223);
            let v = f32::from_bits(0x3000_0000 + (x >> 3) % 0x2000_0000);
            let (n, e) = digits3(v as f64);
            assert_eq!((n, e), exact_digits3(v as f64), "{v:e}");
        }
    }
}
