//! Fixtures and comparison helpers.

use daylight_sky::{format::push_g3, SkyMatrix, Weather};
pub use daylight_testkit::{fixture, read_text, Fixtures::Sky};

/// The Oakland TMY3 year (EPW), kept once for the workspace beside the
/// example projects (scenes/weather/oakland.epw). An absolute path, so
/// that `fixture(Sky, EPW)` is the file itself.
pub const EPW: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../scenes/weather/oakland.epw"
);

pub fn read_weather(name: &str) -> Weather {
    // (a large one is kept as NAME.gz: unpacked into a temporary file)
    daylight_sky::weather::read(daylight_testkit::unpacked(fixture(Sky, name)))
        .expect("fixture weather")
}

/// The data part of a gendaymtx ascii file: rows of elements of 3 tokens.
pub fn data_rows(text: &str) -> Vec<Vec<[String; 3]>> {
    let body = text.split_once("\n\n").map(|(_, b)| b).unwrap_or(text);
    let mut rows = vec![Vec::new()];
    for line in body.lines() {
        if line.is_empty() {
            rows.push(Vec::new());
            continue;
        }
        let t: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(t.len(), 3, "bad line {line:?}");
        rows.last_mut()
            .unwrap()
            .push([t[0].into(), t[1].into(), t[2].into()]);
    }
    while rows.last().is_some_and(|r| r.is_empty()) {
        rows.pop();
    }
    rows
}

pub fn g3(v: f32) -> String {
    let mut b = Vec::new();
    push_g3(&mut b, v);
    String::from_utf8(b).unwrap()
}

/// How two printed tokens compare.
#[derive(Debug, Default)]
pub struct Agreement {
    pub exact: usize,
    pub one_unit: usize,
    pub worse: Vec<String>,
}

impl Agreement {
    /// Compares our value with gendaymtx's printed token.
    pub fn add(&mut self, ours: f32, theirs: &str, at: &str) {
        let o = g3(ours);
        if o == theirs {
            self.exact += 1;
            return;
        }
        let t: f64 = theirs.parse().expect("reference token");
        let unit = if t == 0. {
            1e-30
        } else {
            10f64.powi(t.abs().log10().floor() as i32 - 2)
        };
        if (ours as f64 - t).abs() <= 1.0001 * unit {
            self.one_unit += 1;
        } else if self.worse.len() < 10 {
            self.worse
                .push(format!("{at}: ours {o} gendaymtx {theirs}"));
        } else {
            self.worse.push(String::new());
        }
    }

    /// Every token within one unit of the last printed digit, and at most
    /// `max_off_by_one` of them not identical.
    pub fn assert_ok(&self, what: &str, max_off_by_one: usize) {
        assert!(
            self.worse.is_empty(),
            "{what}: {} tokens differ by more than one unit: {:?}",
            self.worse.len(),
            &self.worse[..self.worse.len().min(10)]
        );
        assert!(
            self.one_unit <= max_off_by_one,
            "{what}: {} tokens one unit off ({} exact)",
            self.one_unit,
            self.exact
        );
        assert!(self.exact > 0, "{what}: nothing compared");
    }
}

/// Compares every element of `m` at columns `cols` with a gendaymtx ascii
/// file holding those columns (in that order).
pub fn compare_columns(m: &SkyMatrix, reference: &str, cols: &[usize]) -> Agreement {
    let rows = data_rows(reference);
    assert_eq!(rows.len(), m.patches(), "rows");
    let mut a = Agreement::default();
    for (p, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), cols.len(), "columns in row {p}");
        for (j, el) in row.iter().enumerate() {
            let v = m.value(p, cols[j]);
            for k in 0..3 {
                a.add(
                    v[k],
                    &el[k],
                    &format!("patch {p} column {} comp {k}", cols[j]),
                );
            }
        }
    }
    a
}

pub fn read_cols(name: &str) -> Vec<usize> {
    read_text(fixture(Sky, name))
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

/// No NaN, no infinity, no negative value.
pub fn assert_clean(m: &SkyMatrix) {
    for (i, v) in m.data().iter().enumerate() {
        assert!(
            v.is_finite() && *v >= 0.,
            "value {v} at patch {} step {}",
            i / 3 / m.steps(),
            i / 3 % m.steps()
        );
    }
}
