//! `output.layout = "honeybee"`: the results folder that
//! honeybee-radiance-postprocess reads (its `_ResultsFolder` and
//! `AnnualDaylight`), written beside our own files:
//!
//! - `grids_info.json`: per sensor grid `count`, `name`, `identifier`,
//!   `group` (empty), `full_id` and `light_path` (one list per window
//!   group, `[["__static_apertures__"]]` without groups);
//! - `sun-up-hours.txt`: the hours of the year (0.5 = the first hour's
//!   middle) of the weather records with any sunlight or skylight
//!   (direct or diffuse above 0), one per line; the arrays keep only these
//!   columns (every other hour is dark, so honeybee's metrics, which count
//!   sun-down occupied hours as zero, see the same year);
//! - `study_info.json`: `timestep` 1 and every record's hour of the year;
//! - `grid_states.json`: per grid, per window group, its state folders
//!   (`<i>_<group>`, as honeybee names them);
//! - `dynamic_schedule.json`: per window group its state index at each of
//!   the 8760 hours (the run's schedule: the windows' own, or LM-83's
//!   operated blinds);
//! - `<group>/<i>_<group>/{total,direct}/<grid>.npy`: the group alone in
//!   state `i`, sensors x sun-up hours, lux, float32 (`__static_apertures__/
//!   default/` for a two-phase run, and for the sun through no group);
//!   `direct` is the direct sun alone (five-phase), what honeybee's ASE and
//!   LEED blinds read.

use std::fmt::Write as _;
use std::io::{Seek as _, SeekFrom, Write as _};

use daylight_matrix::Matrix;

use super::metrics::States;
use super::plan::{GridKind, Plan};
use super::run::{Block, Results, Transmissions};
use super::ProjectError;
use daylight_matrix::product::Backend;

/// The light path of what no window group carries.
const STATIC: &str = "__static_apertures__";

/// The hour of the year at the middle of record `i` (365-day year).
fn hoy(plan: &Plan, i: usize) -> f64 {
    const DAYS: [u32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    let r = &plan.weather.records[i];
    let m = (r.month.clamp(1, 12) - 1) as usize;
    f64::from(DAYS[m] + r.day - 1) * 24.0 + r.hour
}

/// The records with any light.
fn sun_up(plan: &Plan) -> Vec<usize> {
    (0..plan.weather.records.len())
        .filter(|&i| {
            let r = &plan.weather.records[i];
            r.direct > 0.0 || r.diffuse > 0.0
        })
        .collect()
}

/// The header of a NumPy `.npy` (version 1.0) of `rows x cols`
/// little-endian float32, padded to a multiple of 64 bytes.
fn npy_header(rows: usize, cols: usize) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // Magic (6) + version (2) + length (2) + header + newline: a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out
}

/// A NumPy `.npy` (version 1.0) of `rows x cols` little-endian float32
/// whole (the tests' reference for the files written in parts).
#[cfg(test)]
fn npy(rows: usize, cols: usize, data: &[f32]) -> Vec<u8> {
    debug_assert_eq!(data.len(), rows * cols);
    let mut out = npy_header(rows, cols);
    out.reserve(4 * data.len());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

/// A `.npy` of `rows x cols` float32 written a band of rows at a time at
/// their offsets, into a temporary file in the staging folder, named
/// only when finished (a run that fails leaves none).
struct NpyWriter {
    name: String,
    tmp: tempfile::NamedTempFile,
    rows: usize,
    cols: usize,
    data_start: u64,
    /// Whether a value other than zero was written.
    lit: bool,
}

impl NpyWriter {
    fn create(
        out: &super::publish::Results,
        name: String,
        rows: usize,
        cols: usize,
    ) -> Result<NpyWriter, ProjectError> {
        let dir = out.staging_dir();
        let mut tmp = crate::files::temp_in(dir).map_err(super::io_err(dir))?;
        let header = npy_header(rows, cols);
        let path = tmp.path().to_path_buf();
        let f = tmp.as_file_mut();
        f.write_all(&header).map_err(super::io_err(&path))?;
        f.set_len(header.len() as u64 + 4 * (rows * cols) as u64)
            .map_err(super::io_err(&path))?;
        Ok(NpyWriter {
            name,
            tmp,
            rows,
            cols,
            data_start: header.len() as u64,
            lit: false,
        })
    }

    /// Rows `first..` (whole rows of `cols` values).
    fn write_rows(&mut self, first: usize, data: &[f32]) -> Result<(), ProjectError> {
        debug_assert!(data.len().is_multiple_of(self.cols.max(1)));
        debug_assert!(first + data.len() / self.cols.max(1) <= self.rows);
        self.lit |= data.iter().any(|&v| v != 0.0);
        let mut bytes = Vec::with_capacity(4 * data.len());
        for v in data {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let path = self.tmp.path().to_path_buf();
        let f = self.tmp.as_file_mut();
        f.seek(SeekFrom::Start(
            self.data_start + 4 * (first * self.cols) as u64,
        ))
        .map_err(super::io_err(&path))?;
        f.write_all(&bytes).map_err(super::io_err(&path))
    }

    /// Names the finished file in the staging folder; returns where it
    /// is published.
    fn finish(self, out: &mut super::publish::Results) -> Result<String, ProjectError> {
        let to = out.staged(&self.name);
        self.tmp.as_file().sync_all().map_err(super::io_err(&to))?;
        self.tmp
            .persist(&to)
            .map_err(|e| super::io_err(&to)(e.error))?;
        Ok(out.published(&self.name).display().to_string())
    }
}

/// Lux, sensors x the sun-up columns, of an RGB sensors x records matrix.
fn columns_lux(m: &Matrix, cols: &[usize]) -> Result<(usize, Vec<f32>), ProjectError> {
    let e = m.select_columns(cols).to_photometric()?;
    Ok((e.rows(), e.data().to_vec()))
}

/// `a - b`, elementwise (RGB matrices of one shape).
fn minus(a: &Matrix, b: &Matrix) -> Matrix {
    let mut d = a.clone();
    for (x, y) in d.data_mut().iter_mut().zip(b.data()) {
        *x -= y;
    }
    d
}

/// The state folders of window group `w`.
fn state_dirs(plan: &Plan, w: usize) -> Vec<String> {
    let name = plan.windows[w].window.name();
    (0..plan.windows[w].states.len())
        .map(|i| format!("{i}_{name}"))
        .collect()
}

/// The arrays of one sensor grid, each window group alone in each of its
/// states, total and direct, written a block of sensors at a time.
pub(super) struct GridArrays {
    grid: usize,
    up: Vec<usize>,
    /// The files by name, in the order first written.
    files: Vec<NpyWriter>,
    /// The sun through no window group's files: published only if some
    /// block had such light.
    none: Vec<NpyWriter>,
}

impl GridArrays {
    /// The arrays of `grid`, none written yet.
    pub(super) fn new(plan: &Plan, grid: usize) -> GridArrays {
        GridArrays {
            grid,
            up: sun_up(plan),
            files: Vec::new(),
            none: Vec::new(),
        }
    }

    /// Writes the rows of a block of sensors from `first` on into the
    /// arrays of one light path `dir` (`<dir>/total/<grid>.npy` and, with
    /// a direct sun, `<dir>/direct/<grid>.npy`): RGB sensors x records
    /// matrices, as lux of the sun-up columns.
    #[allow(clippy::too_many_arguments)]
    fn put(
        list: &mut Vec<NpyWriter>,
        (up, rows, grid): (&[usize], usize, &str),
        out: &super::publish::Results,
        dir: &str,
        first: usize,
        total: &Matrix,
        direct: Option<&Matrix>,
    ) -> Result<(), ProjectError> {
        for (kind, m) in [("total", Some(total)), ("direct", direct)] {
            let Some(m) = m else { continue };
            let name = format!("{dir}/{kind}/{grid}.npy");
            let (_, data) = columns_lux(m, up)?;
            let i = match list.iter().position(|w| w.name == name) {
                Some(i) => i,
                None => {
                    list.push(NpyWriter::create(out, name, rows, up.len())?);
                    list.len() - 1
                }
            };
            list[i].write_rows(first, &data)?;
        }
        Ok(())
    }

    /// The block of sensors `first..` of the grid.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn block(
        &mut self,
        plan: &Plan,
        first: usize,
        block: &Block,
        res: &Results,
        ts: &Transmissions,
        backend: &dyn Backend,
        out: &super::publish::Results,
    ) -> Result<(), ProjectError> {
        let g = &plan.grids[self.grid];
        let steps: Vec<usize> = (0..plan.weather.records.len()).collect();
        let shape = (self.up.as_slice(), g.senders.len(), g.name.as_str());
        let static_dir = format!("{STATIC}/default");
        if plan.windows.is_empty() {
            let (e, direct) = plan.hourly(block, res, ts, &steps, backend, &|_, _| Some(0))?;
            let f = &mut self.files;
            return Self::put(f, shape, out, &static_dir, first, &e, direct.as_ref());
        }
        // The sun through no window group (five-phase): its own light
        // path (total and direct alike), taken out of each group's
        // products.
        let none = if let Some(cds) = &block.cds {
            let mut e = Matrix::zeros(block.sensors(), steps.len(), 3);
            plan.add_sun_term(&mut e, cds, ts, &steps, &|_, _| None);
            Self::put(&mut self.none, shape, out, &static_dir, first, &e, Some(&e))?;
            Some(e)
        } else {
            None
        };
        for (wi, w) in plan.windows.iter().enumerate() {
            for (si, dir) in state_dirs(plan, wi).iter().enumerate() {
                let (mut e, mut direct) =
                    plan.hourly(block, res, ts, &steps, backend, &move |x, _| {
                        (x == wi).then_some(si)
                    })?;
                if let Some(n) = &none {
                    e = minus(&e, n);
                    direct = direct.map(|d| minus(&d, n));
                }
                let path = format!("{}/{dir}", w.window.name());
                Self::put(
                    &mut self.files,
                    shape,
                    out,
                    &path,
                    first,
                    &e,
                    direct.as_ref(),
                )?;
            }
        }
        Ok(())
    }

    /// Names the finished arrays (the sun through no group's first, if
    /// any block had it); returns the files written.
    pub(super) fn finish(
        self,
        out: &mut super::publish::Results,
    ) -> Result<Vec<String>, ProjectError> {
        let lit = self.none.iter().any(|w| w.lit);
        let mut written = Vec::new();
        for w in self.none.into_iter().filter(|_| lit).chain(self.files) {
            written.push(w.finish(out)?);
        }
        Ok(written)
    }
}

/// The folder's JSON and text files.
pub(super) fn folder(
    plan: &Plan,
    states: &States,
    out: &mut super::publish::Results,
) -> Result<Vec<String>, ProjectError> {
    let mut written = Vec::new();
    let mut put = |name: &str, text: String| -> Result<(), ProjectError> {
        super::run::write_atomic(&out.staged(name), text.as_bytes())?;
        written.push(out.published(name).display().to_string());
        Ok(())
    };
    let grids: Vec<&super::plan::Grid> = plan
        .grids
        .iter()
        .filter(|g| g.kind == GridKind::Sensors)
        .collect();
    let light_path: Vec<Vec<String>> = if plan.windows.is_empty() {
        vec![vec![STATIC.to_string()]]
    } else {
        plan.windows
            .iter()
            .map(|w| vec![w.window.name().to_string()])
            .collect()
    };
    let info: Vec<serde_json::Value> = grids
        .iter()
        .map(|g| {
            serde_json::json!({
                "count": g.senders.len(),
                "name": g.name,
                "identifier": g.name,
                "group": "",
                "full_id": g.name,
                "light_path": light_path,
            })
        })
        .collect();
    put(
        "grids_info.json",
        serde_json::to_string_pretty(&info).expect("plain data"),
    )?;
    let mut t = String::new();
    for i in sun_up(plan) {
        let _ = writeln!(t, "{}", hoy(plan, i));
    }
    put("sun-up-hours.txt", t)?;
    let hours: Vec<f64> = (0..plan.weather.records.len())
        .map(|i| hoy(plan, i))
        .collect();
    put(
        "study_info.json",
        serde_json::json!({"timestep": 1, "study_hours": hours}).to_string(),
    )?;
    let mut gs = serde_json::Map::new();
    let mut dynamic = serde_json::Map::new();
    for g in &grids {
        let mut m = serde_json::Map::new();
        for wi in 0..plan.windows.len() {
            m.insert(
                plan.windows[wi].window.name().to_string(),
                serde_json::json!(state_dirs(plan, wi)),
            );
        }
        gs.insert(g.name.clone(), serde_json::Value::Object(m));
    }
    for (wi, w) in plan.windows.iter().enumerate() {
        // 8760 values, by hour of the year.
        let mut sched = vec![0usize; 8760];
        for (i, &s) in states.schedule[wi].iter().enumerate() {
            let h = hoy(plan, i).floor() as usize;
            if h < 8760 {
                sched[h] = s;
            }
        }
        let is_static = sched.iter().all(|&s| s == sched[0]);
        dynamic.insert(
            w.window.name().to_string(),
            serde_json::json!({"identifier": w.window.name(), "schedule": sched, "is_static": is_static}),
        );
    }
    put(
        "grid_states.json",
        serde_json::to_string_pretty(&gs).expect("plain data"),
    )?;
    put(
        "dynamic_schedule.json",
        serde_json::Value::Object(dynamic).to_string(),
    )?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::npy;

    /// The header as numpy writes it (numpy.save of a (2, 3) float32
    /// array: the same 128 bytes of header, padded to 64).
    #[test]
    fn npy_header_and_data() {
        let b = npy(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        let h = std::str::from_utf8(&b[10..10 + hl]).unwrap();
        assert_eq!(
            h.trim_end(),
            "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"
        );
        assert!(h.ends_with('\n'));
        assert_eq!(b.len(), 10 + hl + 24);
        assert_eq!(&b[10 + hl..10 + hl + 4], &1.0f32.to_le_bytes());
    }
}
