//! What a results folder holds, found by reading its names and small
//! files once at start: the sensor grids (`<grid>.ill.mtx`, the five-phase
//! `<grid>.direct.ill.mtx`, the sensors' positions and areas from
//! `metrics/<grid>.csv`), the hours (month, day, hour of each row, from
//! `<grid>.ill.csv`'s first three fields, or a standard year of 8760 / 8784
//! rows), the occupied hours (the `[metrics]` occupancy the run noted in
//! `metrics/summary.json`; an `occupancy_file` lives beside the config,
//! not in the results, so then DA and UDI count the lit hours and the
//! page says so), the views' images (`<view>_MMDD_HHMM.hdr|exr`),
//! the window groups' shading states (`metrics/<group>.states.csv`) and
//! glare tables (the run's `<view>.glare.csv`: `month,day,hour,ev_lux,dgp,...`;
//! or a `glare.csv` of `hour,dgp,...` with the row index as hour).
//!
//! Only the matrices' headers are read here; their values are read later,
//! a row or a column at a time ([`crate::data`]).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::data::MatrixFile;
use crate::ViewerError;

/// A CSV whose first three fields give the hours is read only up to this
/// size; past it a standard year is assumed (the whole file would be read
/// to find its line starts).
const CSV_HOURS_LIMIT: u64 = 64 << 20;

/// The hours (rows) of the results.
#[derive(Clone, Debug, Serialize)]
pub struct Hours {
    /// Month (1-12) of each row.
    pub month: Vec<u8>,
    /// Day of the month of each row.
    pub day: Vec<u8>,
    /// Hour of the day (the weather's, e.g. 12.5 for the middle of noon's hour).
    pub hour: Vec<f32>,
    /// Where the hours came from.
    pub source: String,
    /// Occupied rows (1) where the run's occupancy is known.
    pub occupied: Option<Vec<u8>>,
    /// How the occupancy was found.
    pub occupancy_source: Option<String>,
}

impl Hours {
    /// Rows.
    pub fn len(&self) -> usize {
        self.month.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.month.is_empty()
    }

    /// A standard (non-leap or leap) year of `n` hourly rows, each hour
    /// at its middle as the weather readers give it.
    fn standard_year(n: usize) -> Option<Hours> {
        let leap = match n {
            8760 => false,
            8784 => true,
            _ => return None,
        };
        let mut days = [31u8, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        if leap {
            days[1] = 29;
        }
        let mut h = Hours {
            month: Vec::with_capacity(n),
            day: Vec::with_capacity(n),
            hour: Vec::with_capacity(n),
            source: format!("a standard year of {n} hourly rows"),
            occupied: None,
            occupancy_source: None,
        };
        for (m, &d) in days.iter().enumerate() {
            for day in 1..=d {
                for hr in 0..24 {
                    h.month.push(m as u8 + 1);
                    h.day.push(day);
                    h.hour.push(hr as f32 + 0.5);
                }
            }
        }
        Some(h)
    }

    /// Rows numbered 0.. with no dates.
    fn numbered(n: usize) -> Hours {
        Hours {
            month: vec![0; n],
            day: vec![0; n],
            hour: (0..n).map(|i| i as f32).collect(),
            source: format!("{n} rows without dates"),
            occupied: None,
            occupancy_source: None,
        }
    }

    /// The first three fields (month, day, hour) of each data line of a
    /// `<grid>.ill.csv`, read a line at a time.
    fn from_csv(path: &Path) -> Result<Hours, ViewerError> {
        let file = std::fs::File::open(path).map_err(ViewerError::io(path))?;
        let mut r = BufReader::with_capacity(1 << 20, file);
        let mut h = Hours::numbered(0);
        h.source = format!("{} (month, day, hour)", file_name(path));
        let mut line = Vec::new();
        let mut n = 0usize;
        loop {
            line.clear();
            // Only the start of each line is kept: read up to the newline.
            let got = r
                .read_until(b'\n', &mut line)
                .map_err(ViewerError::io(path))?;
            if got == 0 {
                break;
            }
            n += 1;
            if n == 1 {
                continue; // month,day,hour,s0,...
            }
            let text = String::from_utf8_lossy(&line[..line.len().min(64)]);
            let mut f = text.split(',');
            let bad = || ViewerError::Format {
                path: path.to_path_buf(),
                message: format!("line {n}: not month,day,hour,..."),
            };
            let month: u8 = f
                .next()
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(bad)?;
            let day: u8 = f
                .next()
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(bad)?;
            let hour: f32 = f
                .next()
                .and_then(|v| v.trim().parse().ok())
                .ok_or_else(bad)?;
            h.month.push(month);
            h.day.push(day);
            h.hour.push(hour);
        }
        Ok(h)
    }
}

/// One sensor grid.
#[derive(Debug, Serialize)]
pub struct Grid {
    /// The grid's name.
    pub name: String,
    /// Sensors.
    pub sensors: usize,
    /// Rows (hours) of its matrix.
    pub hours: usize,
    /// Whether the direct sun alone (`<grid>.direct.ill.mtx`) is there.
    pub direct: bool,
    /// Sensor positions (x, y, z), where `metrics/<grid>.csv` gives them.
    pub positions: Option<Vec<[f32; 3]>>,
    /// Cell areas in m2, where `metrics/<grid>.csv` gives them.
    pub areas: Option<Vec<f32>>,
    /// The run's per-sensor metrics (`metrics/<grid>.csv` columns by name:
    /// `da_pct`, `ase_hours`...), where present.
    pub metrics: BTreeMap<String, Vec<f32>>,
    #[serde(skip)]
    pub(crate) total: MatrixFile,
    #[serde(skip)]
    pub(crate) direct_file: Option<MatrixFile>,
}

/// One luminance image of a view.
#[derive(Clone, Debug, Serialize)]
pub struct Image {
    /// Its file name in the folder.
    pub file: String,
    /// The row (hour) of the results it shows, where its date is one of them.
    pub row: Option<usize>,
    /// Month, day, hour and minute from its name.
    pub month: u8,
    /// Day of the month.
    pub day: u8,
    /// Hour of the day.
    pub hour: u8,
    /// Minute.
    pub minute: u8,
}

/// A view and its images.
#[derive(Clone, Debug, Serialize)]
pub struct ViewImages {
    /// The view's name.
    pub name: String,
    /// Its images, by date.
    pub images: Vec<Image>,
}

/// A window group's shading state at every row.
#[derive(Clone, Debug, Serialize)]
pub struct States {
    /// The group's name.
    pub group: String,
    /// Its state names, in order of first appearance.
    pub names: Vec<String>,
    /// The state (an index into `names`) at each row.
    pub index: Vec<u8>,
}

/// DGP per row of a view, from a glare table.
#[derive(Clone, Debug, Serialize)]
pub struct Glare {
    /// The table's path in the folder.
    pub file: String,
    /// DGP at each row (`null` where the table has none).
    pub dgp: Vec<Option<f32>>,
}

/// A results folder, as found.
#[derive(Debug, Serialize)]
pub struct Folder {
    /// The folder's name as given.
    pub name: String,
    /// The hours of the results.
    pub hours: Hours,
    /// Sensor grids.
    pub grids: Vec<Grid>,
    /// Views and their images.
    pub views: Vec<ViewImages>,
    /// Shading states of the window groups.
    pub states: Vec<States>,
    /// Glare tables.
    pub glare: Vec<Glare>,
    /// `metrics/summary.json` as written, if any.
    pub summary: Option<serde_json::Value>,
    /// DA and UDI thresholds of the run (lux), or the usual ones.
    pub thresholds: Thresholds,
    #[serde(skip)]
    pub(crate) root: PathBuf,
}

/// The DA and UDI thresholds (lux).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Thresholds {
    /// DA.
    pub da: f32,
    /// UDI's lower bound.
    pub udi_low: f32,
    /// UDI's upper bound.
    pub udi_high: f32,
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
}

/// `<view>_MMDD_HHMM.<ext>` split into the view and its date.
fn image_name(name: &str) -> Option<(String, [u8; 4])> {
    let stem = name
        .strip_suffix(".hdr")
        .or_else(|| name.strip_suffix(".exr"))?;
    let (rest, hhmm) = stem.rsplit_once('_')?;
    let (view, mmdd) = rest.rsplit_once('_')?;
    let digits = |s: &str| s.len() == 4 && s.bytes().all(|b| b.is_ascii_digit());
    if view.is_empty() || !digits(mmdd) || !digits(hhmm) {
        return None;
    }
    let two = |s: &str, i: usize| s[i..i + 2].parse::<u8>().ok();
    Some((
        view.to_string(),
        [two(mmdd, 0)?, two(mmdd, 2)?, two(hhmm, 0)?, two(hhmm, 2)?],
    ))
}

/// The sensors' positions, areas and metrics of `metrics/<grid>.csv`.
type SensorTable = (
    Option<Vec<[f32; 3]>>,
    Option<Vec<f32>>,
    BTreeMap<String, Vec<f32>>,
);

fn sensor_table(path: &Path, sensors: usize) -> Result<SensorTable, ViewerError> {
    let none = (None, None, BTreeMap::new());
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(none);
    };
    let mut lines = text.lines();
    let Some(head) = lines.next() else {
        return Ok(none);
    };
    let names: Vec<&str> = head.split(',').collect();
    let mut cols: Vec<Vec<f32>> = vec![Vec::with_capacity(sensors); names.len()];
    for (i, line) in lines.enumerate() {
        for (c, v) in line.split(',').enumerate().take(names.len()) {
            // An empty field (ASE hours without the direct sun) is NaN.
            let x = if v.is_empty() {
                f32::NAN
            } else {
                v.parse().map_err(|_| ViewerError::Format {
                    path: path.to_path_buf(),
                    message: format!("line {}: {v:?} is not a number", i + 2),
                })?
            };
            cols[c].push(x);
        }
    }
    if cols.iter().any(|c| c.len() != sensors) {
        return Err(ViewerError::Format {
            path: path.to_path_buf(),
            message: format!("not one line per sensor of the {sensors} of its matrix"),
        });
    }
    let col = |n: &str| names.iter().position(|&h| h == n).map(|i| cols[i].clone());
    let positions = match (col("x"), col("y"), col("z")) {
        (Some(x), Some(y), Some(z)) => Some((0..sensors).map(|i| [x[i], y[i], z[i]]).collect()),
        _ => None,
    };
    let areas = col("area_m2");
    let mut metrics = BTreeMap::new();
    for (i, n) in names.iter().enumerate() {
        if !matches!(*n, "sensor" | "x" | "y" | "z" | "area_m2") {
            metrics.insert((*n).to_string(), cols[i].clone());
        }
    }
    Ok((positions, areas, metrics))
}

/// One state name per line: the names (in order of first appearance) and
/// each line's index.
fn states_file(path: &Path, group: &str) -> Result<States, ViewerError> {
    let text = std::fs::read_to_string(path).map_err(ViewerError::io(path))?;
    let mut names: Vec<String> = Vec::new();
    let mut index = Vec::new();
    for l in text.lines() {
        let l = l.trim();
        let i = match names.iter().position(|n| n == l) {
            Some(i) => i,
            None => {
                names.push(l.to_string());
                names.len() - 1
            }
        };
        index.push(u8::try_from(i).map_err(|_| ViewerError::Format {
            path: path.to_path_buf(),
            message: "more than 255 states".into(),
        })?);
    }
    Ok(States {
        group: group.to_string(),
        names,
        index,
    })
}

/// `hour,dgp,...` lines: DGP by row.
fn glare_file(path: &Path, rel: String, hours: &Hours) -> Option<Glare> {
    let rows = hours.month.len();
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next()?.split(',').collect();
    let col = |name: &str| head.iter().position(|&h| h == name);
    let (hc, dc) = (col("hour")?, col("dgp")?);
    // The run's `<view>.glare.csv` names each row by month, day and the
    // weather's hour; a plain table by the row's index in `hour`.
    let dated = match (col("month"), col("day")) {
        (Some(m), Some(d)) => Some((m, d)),
        _ => None,
    };
    let row_of: std::collections::HashMap<(u8, u8, u32), usize> = (0..rows)
        .map(|r| {
            (
                (
                    hours.month[r],
                    hours.day[r],
                    (hours.hour[r] * 60.0).round() as u32,
                ),
                r,
            )
        })
        .collect();
    let mut dgp = vec![None; rows];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let (Some(h), Some(d)) = (f.get(hc), f.get(dc)) else {
            continue;
        };
        let Ok(d) = d.parse::<f32>() else {
            continue;
        };
        let row = match dated {
            Some((mc, dc)) => {
                let m = f.get(mc).and_then(|v| v.parse::<u8>().ok());
                let day = f.get(dc).and_then(|v| v.parse::<u8>().ok());
                let hour = h.parse::<f32>().ok();
                match (m, day, hour) {
                    (Some(m), Some(day), Some(hour)) => {
                        row_of.get(&(m, day, (hour * 60.0).round() as u32)).copied()
                    }
                    _ => None,
                }
            }
            None => h.parse::<usize>().ok(),
        };
        if let Some(r) = row.filter(|&r| r < rows) {
            dgp[r] = Some(d);
        }
    }
    Some(Glare { file: rel, dgp })
}

/// The occupancy the run noted: `occupancy: A:00 to B:00 every day` in
/// `metrics/summary.json`'s notes.
fn occupancy(summary: &serde_json::Value, hours: &Hours) -> Option<(Vec<u8>, String)> {
    let notes = summary.get("notes")?.as_array()?;
    for n in notes.iter().filter_map(|n| n.as_str()) {
        let Some(rest) = n.strip_prefix("occupancy: ") else {
            continue;
        };
        let (a, rest) = rest.split_once(":00 to ")?;
        let (b, _) = rest.split_once(":00 every day")?;
        let (a, b): (u32, u32) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
        let flags = hours
            .hour
            .iter()
            .map(|&h| {
                let h = h.floor() as u32;
                u8::from(a <= h && h < b)
            })
            .collect();
        return Some((
            flags,
            format!("the run's metrics: {a}:00 to {b}:00 every day"),
        ));
    }
    None
}

impl Folder {
    /// Reads what `dir` holds (names, headers and small files).
    pub fn open(dir: &Path) -> Result<Folder, ViewerError> {
        let root = dir.canonicalize().map_err(ViewerError::io(dir))?;
        if !root.is_dir() {
            return Err(ViewerError::Format {
                path: dir.to_path_buf(),
                message: "not a folder".into(),
            });
        }
        let mut names: Vec<String> = std::fs::read_dir(&root)
            .map_err(ViewerError::io(&root))?
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let mut grids = Vec::new();
        for n in &names {
            let Some(g) = n.strip_suffix(".ill.mtx") else {
                continue;
            };
            if g.ends_with(".direct") {
                continue;
            }
            let total = MatrixFile::open(&root.join(n))?;
            let direct_name = format!("{g}.direct.ill.mtx");
            let direct_file = if names.contains(&direct_name) {
                Some(MatrixFile::open(&root.join(&direct_name))?)
            } else {
                None
            };
            let (positions, areas, metrics) =
                sensor_table(&root.join("metrics").join(format!("{g}.csv")), total.cols)?;
            grids.push(Grid {
                name: g.to_string(),
                sensors: total.cols,
                hours: total.rows,
                direct: direct_file.is_some(),
                positions,
                areas,
                metrics,
                total,
                direct_file,
            });
        }
        let rows = grids.first().map_or(0, |g| g.hours);
        let mut hours = None;
        for g in &grids {
            let csv = root.join(format!("{}.ill.csv", g.name));
            if csv.metadata().is_ok_and(|m| m.len() <= CSV_HOURS_LIMIT) {
                let h = Hours::from_csv(&csv)?;
                if h.len() == rows {
                    hours = Some(h);
                    break;
                }
            }
        }
        let mut hours = hours
            .or_else(|| Hours::standard_year(rows))
            .unwrap_or_else(|| Hours::numbered(rows));
        let summary: Option<serde_json::Value> = std::fs::read(root.join("metrics/summary.json"))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok());
        if let Some((flags, how)) = summary.as_ref().and_then(|s| occupancy(s, &hours)) {
            hours.occupied = Some(flags);
            hours.occupancy_source = Some(how);
        }
        let thresholds = summary
            .as_ref()
            .and_then(|s| s.get("thresholds"))
            .and_then(|t| {
                let da = t.get("da_lux")?.as_f64()? as f32;
                let udi = t.get("udi_lux")?.as_array()?;
                Some(Thresholds {
                    da,
                    udi_low: udi.first()?.as_f64()? as f32,
                    udi_high: udi.get(1)?.as_f64()? as f32,
                })
            })
            .unwrap_or(Thresholds {
                da: 300.0,
                udi_low: 100.0,
                udi_high: 3000.0,
            });
        // Views: images by name, each matched to its row (the first row of
        // its month, day and clock hour).
        let mut row_of = std::collections::HashMap::new();
        for i in (0..hours.len()).rev() {
            row_of.insert(
                (hours.month[i], hours.day[i], hours.hour[i].floor() as u8),
                i,
            );
        }
        let mut views: BTreeMap<String, Vec<Image>> = BTreeMap::new();
        for n in &names {
            if let Some((view, [month, day, hour, minute])) = image_name(n) {
                let row = row_of.get(&(month, day, hour)).copied();
                views.entry(view).or_default().push(Image {
                    file: n.clone(),
                    row,
                    month,
                    day,
                    hour,
                    minute,
                });
            }
        }
        let views = views
            .into_iter()
            .map(|(name, mut images)| {
                images.sort_by_key(|i| (i.month, i.day, i.hour, i.minute));
                ViewImages { name, images }
            })
            .collect();
        // Shading states.
        let mut states = Vec::new();
        if let Ok(rd) = std::fs::read_dir(root.join("metrics")) {
            let mut files: Vec<String> = rd
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".states.csv"))
                .collect();
            files.sort();
            for f in files {
                let group = f.trim_end_matches(".states.csv");
                states.push(states_file(&root.join("metrics").join(&f), group)?);
            }
        }
        // Glare tables: the run's `<view>.glare.csv`, glare.csv at the top
        // or one folder down.
        let mut glare = Vec::new();
        let mut tables: Vec<String> = std::fs::read_dir(&root)
            .map(|rd| {
                rd.filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| n.ends_with(".glare.csv") || n == "glare.csv")
                    .collect()
            })
            .unwrap_or_default();
        tables.sort();
        for t in tables {
            if let Some(g) = glare_file(&root.join(&t), t, &hours) {
                glare.push(g);
            }
        }
        if let Ok(rd) = std::fs::read_dir(&root) {
            let mut dirs: Vec<String> = rd
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n != "cache" && !n.starts_with('.'))
                .collect();
            dirs.sort();
            for d in dirs {
                let rel = format!("{d}/glare.csv");
                if let Some(g) = glare_file(&root.join(&rel), rel, &hours) {
                    glare.push(g);
                }
            }
        }
        Ok(Folder {
            name: dir.display().to_string(),
            hours,
            grids,
            views,
            states,
            glare,
            summary,
            thresholds,
            root,
        })
    }

    /// The folder's canonical path.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The grid named `name`.
    pub fn grid(&self, name: &str) -> Option<&Grid> {
        self.grids.iter().find(|g| g.name == name)
    }

    /// Whether `file` is one of the views' images.
    pub fn image(&self, file: &str) -> Option<&Image> {
        self.views
            .iter()
            .flat_map(|v| &v.images)
            .find(|i| i.file == file)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_names_split_into_view_and_date() {
        assert_eq!(
            image_name("occupant_0321_1230.hdr"),
            Some(("occupant".into(), [3, 21, 12, 30]))
        );
        assert_eq!(
            image_name("a_b_1221_1500.exr"),
            Some(("a_b".into(), [12, 21, 15, 0]))
        );
        assert_eq!(image_name("occupant_321_1230.hdr"), None);
        assert_eq!(image_name("desks.ill.mtx"), None);
    }

    #[test]
    fn a_standard_year_has_its_days() {
        let h = Hours::standard_year(8760).unwrap();
        assert_eq!(h.len(), 8760);
        // 1 March 00:30 is hour 59 * 24.
        assert_eq!(
            (h.month[59 * 24], h.day[59 * 24], h.hour[59 * 24]),
            (3, 1, 0.5)
        );
        assert_eq!((h.month[8759], h.day[8759]), (12, 31));
        let l = Hours::standard_year(8784).unwrap();
        assert_eq!((l.month[59 * 24], l.day[59 * 24]), (2, 29));
    }
}
