//! Running a plan: each unit from the cache or computed, then the outputs,
//! written atomically, and a summary of what ran.

use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

use daylight_matrix::io;
use daylight_matrix::{Format, Header, Matrix};
use daylight_sky::{sky_matrix, ReinhartSky};
use daylight_trace::Receivers;

use super::plan::{Plan, UnitKind};
use super::ProjectError;

/// Progress reports of a run; every method has a default that ignores it.
pub trait Observer {
    /// A stage begins; `total` units of progress will follow.
    fn start(&mut self, stage: &str, total: u64) {
        let _ = (stage, total);
    }
    /// `done` of the stage's units are finished.
    fn progress(&mut self, done: u64) {
        let _ = done;
    }
    /// The stage ended.
    fn finish(&mut self, report: &StageReport) {
        let _ = report;
    }
}

/// What one stage did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StageReport {
    /// The unit's description.
    pub stage: String,
    /// Its cache key.
    pub key: String,
    /// Read from the cache instead of computed.
    pub cached: bool,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// What a run did and wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    /// The configuration file.
    pub config: String,
    /// The method.
    pub method: String,
    /// The backend of the products.
    pub backend: String,
    /// Every stage, in order.
    pub stages: Vec<StageReport>,
    /// Files written.
    pub outputs: Vec<String>,
    /// Total wall time in seconds.
    pub seconds: f64,
}

impl Summary {
    /// The summary as text for people.
    pub fn text(&self) -> String {
        let mut s = format!("{}: {} on {}\n", self.config, self.method, self.backend);
        for st in &self.stages {
            s += &format!(
                "  {:>8.2} s  {}{}\n",
                st.seconds,
                if st.cached { "[cache] " } else { "" },
                st.stage
            );
        }
        let hits = self.stages.iter().filter(|s| s.cached).count();
        s += &format!("  {:>8.2} s  total; {hits} cache hits\n", self.seconds);
        for o in &self.outputs {
            s += &format!("  wrote {o}\n");
        }
        s
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ProjectError + '_ {
    move |e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// Writes `text` to `path` through a temporary file in the same folder.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ProjectError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .prefix(".daylight-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io_err(path))?;
    tmp.write_all(bytes).map_err(io_err(path))?;
    tmp.persist(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e.error,
    })?;
    Ok(())
}

impl Plan {
    /// Runs every unit (from the cache where it can) and writes the outputs.
    pub fn run(&self, obs: &mut dyn Observer) -> Result<Summary, ProjectError> {
        let t0 = Instant::now();
        std::fs::create_dir_all(&self.cache_dir).map_err(io_err(&self.cache_dir))?;
        let header = |what: &str| {
            Header::with_command(format!(
                "daylight run {} ({what})",
                self.config_path.display()
            ))
        };
        let mut stages = Vec::new();
        let mut sky: Option<Matrix> = None;
        let mut dcs: Vec<Vec<Matrix>> = vec![Vec::new(); self.grids.len()];
        let mut outputs = Vec::new();
        let (backend, notice) = crate::backend::select(self.backend)?;
        if let Some(n) = notice {
            obs.start(&n, 0);
        }
        let mut hours: Vec<usize> = Vec::new();
        for u in &self.units {
            let start = Instant::now();
            obs.start(&u.description, 1);
            let mut cached = u.cached;
            match &u.kind {
                UnitKind::Sky => {
                    let path = self.cache_dir.join(format!("sky-{}.mtx", u.key));
                    // A cached sky is used when it has one column per
                    // weather record, which is what the options here make.
                    let n = self.weather.records.len();
                    let m = if cached {
                        io::read(&path)
                            .map(|(m, _)| m)
                            .ok()
                            .filter(|m| m.cols() == n)
                    } else {
                        None
                    };
                    let m = match m {
                        Some(m) => m,
                        None => {
                            cached = false;
                            let s = sky_matrix(&self.weather, &self.sky)?;
                            hours = s.records.clone();
                            let m = s.into_matrix();
                            io::write(&path, &m, &header("sky"), Format::Float)?;
                            m
                        }
                    };
                    if hours.is_empty() {
                        hours = (0..n).collect();
                    }
                    sky = Some(m);
                }
                UnitKind::Dc { grid, sensors } => {
                    let path = self.cache_dir.join(format!("dc-{}.mtx", u.key));
                    let m = if cached {
                        io::read(&path).map(|(m, _)| m).ok()
                    } else {
                        None
                    };
                    let m = match m {
                        Some(m) => m,
                        None => {
                            cached = false;
                            let rec = Receivers::sky(ReinhartSky::new(self.sky.subdivision)?);
                            let senders = self.senders(*grid, sensors.clone());
                            // Pieces of 8 sensors, for progress; the rows do
                            // not depend on the piece size.
                            let mut m = Matrix::zeros(senders.len(), rec.bins(), 3);
                            obs.start(&u.description, senders.len() as u64);
                            for (i, chunk) in senders.chunks(8).enumerate() {
                                let first = sensors.start + i * 8;
                                let part = self.tracer.trace_from(first, chunk, &rec, &self.params);
                                for r in 0..part.rows() {
                                    m.row_mut(i * 8 + r).copy_from_slice(part.row(r));
                                }
                                obs.progress((i * 8 + chunk.len()) as u64);
                            }
                            io::write(&path, &m, &header("daylight coefficients"), Format::Float)?;
                            m
                        }
                    };
                    dcs[*grid].push(m);
                }
                UnitKind::Product { grid } => {
                    let s = sky.as_ref().expect("the sky unit comes first");
                    let parts = &dcs[*grid];
                    let rows: usize = parts.iter().map(Matrix::rows).sum();
                    let mut data = Vec::with_capacity(rows * s.rows() * 3);
                    for p in parts {
                        data.extend_from_slice(p.data());
                    }
                    let dc = Matrix::from_vec(rows, s.rows(), 3, data)?;
                    let e = backend.multiply(&dc, s)?.to_photometric()?;
                    let ill = e.transpose(); // hours x sensors, as .ill files
                    let name = &self.grids[*grid].name;
                    std::fs::create_dir_all(&self.out_dir).map_err(io_err(&self.out_dir))?;
                    let mtx = self.out_dir.join(format!("{name}.ill.mtx"));
                    io::write(
                        &mtx,
                        &ill,
                        &header("illuminance in lux, hours x sensors"),
                        Format::Float,
                    )?;
                    let csv = self.out_dir.join(format!("{name}.ill.csv"));
                    write_atomic(&csv, self.csv(&ill, &hours).as_bytes())?;
                    outputs.push(mtx.display().to_string());
                    outputs.push(csv.display().to_string());
                }
            }
            let report = StageReport {
                stage: u.description.clone(),
                key: u.key.clone(),
                cached,
                seconds: start.elapsed().as_secs_f64(),
            };
            obs.finish(&report);
            stages.push(report);
        }
        let mut summary = Summary {
            config: self.config_path.display().to_string(),
            method: self.method.0.name().into(),
            backend: backend.name(),
            stages,
            outputs,
            seconds: t0.elapsed().as_secs_f64(),
        };
        let json_path = self.out_dir.join("summary.json");
        let text_path = self.out_dir.join("summary.txt");
        summary.outputs.push(json_path.display().to_string());
        summary.outputs.push(text_path.display().to_string());
        let json = serde_json::to_string_pretty(&summary).expect("plain data serialises");
        write_atomic(&json_path, json.as_bytes())?;
        write_atomic(&text_path, summary.text().as_bytes())?;
        Ok(summary)
    }

    /// `month,day,hour,<sensor 0>,...` with one line per time step, lux.
    fn csv(&self, ill: &Matrix, hours: &[usize]) -> String {
        let mut s = String::from("month,day,hour");
        for i in 0..ill.cols() {
            s += &format!(",s{i}");
        }
        s.push('\n');
        for t in 0..ill.rows() {
            let r = hours.get(t).map(|&i| &self.weather.records[i]);
            match r {
                Some(r) => s += &format!("{},{},{}", r.month, r.day, r.hour),
                None => s += &format!(",,{t}"),
            }
            for v in ill.row(t) {
                s += &format!(",{v:.1}");
            }
            s.push('\n');
        }
        s
    }
}
