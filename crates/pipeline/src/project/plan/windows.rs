//! Plan stage: the window groups (the configured ones, or one per BSDF
//! material), their shading states and the schedule that picks a state
//! per weather time step.

use std::path::{Path, PathBuf};

use daylight_scene::Scene;
use daylight_sky::weather::Weather;
use daylight_trace::{bsdf_windows, window_of_material};

use super::super::{Project, ProjectError};
use super::{PlanWindow, ShadingState};

/// The window groups: the configured ones, or one per BSDF material. A
/// state's BSDF far from reciprocal or non-physical adds a warning.
pub(super) fn plan_windows(
    p: &Project,
    scene: &Scene,
    weather: &Weather,
    warnings: &mut Vec<String>,
) -> Result<Vec<PlanWindow>, ProjectError> {
    let c = &p.config;
    let werr = |e: daylight_trace::WindowError| ProjectError::Config {
        path: p.path.clone(),
        message: e.to_string(),
    };
    if c.windows.is_empty() {
        let mut out = Vec::new();
        for w in bsdf_windows(scene).map_err(werr)? {
            let file = bsdf_file_of(scene, w.name()).ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!("BSDF material {:?} names no file", w.name()),
            })?;
            let key = format!("the BSDF of material {:?}", w.name());
            warnings.extend(check_bsdf(p, &key, &file)?);
            out.push(PlanWindow {
                window: w,
                states: vec![ShadingState {
                    name: "default".into(),
                    bsdf: file,
                }],
                schedule: vec![0; weather.records.len()],
            });
        }
        return Ok(out);
    }
    let mut out = Vec::new();
    for (i, g) in c.windows.iter().enumerate() {
        let key = |k: &str| format!("windows[{i}].{k}");
        let up =
            g.up.or_else(|| bsdf_up_of(scene, &g.material))
                .unwrap_or([0.0, 0.0, 1.0]);
        let w = window_of_material(scene, &g.material, up)
            .map_err(werr)?
            .ok_or_else(|| ProjectError::Config {
                path: p.path.clone(),
                message: format!(
                    "{} = {:?}: no polygon of that material in the scene",
                    key("material"),
                    g.material
                ),
            })?;
        let mut states = Vec::new();
        if g.states.is_empty() {
            let file = match &g.bsdf {
                Some(f) => p.existing(&key("bsdf"), f)?,
                None => bsdf_file_of(scene, &g.material).ok_or_else(|| ProjectError::Config {
                    path: p.path.clone(),
                    message: format!(
                        "{}: material {:?} is not a BSDF; give the window's bsdf = \"FILE.xml\"",
                        key("bsdf"),
                        g.material
                    ),
                })?,
            };
            states.push(ShadingState {
                name: "default".to_string(),
                bsdf: file,
            });
        } else {
            for (j, s) in g.states.iter().enumerate() {
                states.push(ShadingState {
                    name: s.name.clone(),
                    bsdf: p.existing(&key(&format!("states[{j}].bsdf")), &s.bsdf)?,
                });
            }
        }
        for (j, st) in states.iter().enumerate() {
            let k = if g.states.is_empty() {
                key("bsdf")
            } else {
                key(&format!("states[{j}].bsdf"))
            };
            warnings.extend(check_bsdf(p, &k, &st.bsdf)?);
        }
        let n = weather.records.len();
        let schedule = match &g.schedule {
            // LM-83's operated blinds make the schedule (metrics.blinds).
            None if states.len() > 1 && !operated(p) => {
                return Err(ProjectError::Config {
                    path: p.path.clone(),
                    message: format!(
                        "{}: {} shading states need a schedule (one state name per time step)",
                        key("schedule"),
                        states.len()
                    ),
                })
            }
            None => vec![0; n],
            Some(f) => {
                let path = p.existing(&key("schedule"), f)?;
                read_schedule(&path, &states, n)?
            }
        };
        out.push(PlanWindow {
            window: w.renamed(&g.name),
            states,
            schedule,
        });
    }
    Ok(out)
}

/// Whether `[metrics]` operates the blinds (LM-83), making the schedule.
fn operated(p: &Project) -> bool {
    p.config
        .metrics
        .as_ref()
        .is_some_and(|m| m.blinds == super::super::config::BlindsMode::Lm83)
}

/// Parses the WINDOW XML a window state names, so that a broken file is
/// refused by the plan, before anything is traced or written.
fn check_bsdf(p: &Project, key: &str, file: &Path) -> Result<Vec<String>, ProjectError> {
    let b = daylight_bsdf::Bsdf::load(file).map_err(|e| ProjectError::Config {
        path: p.path.clone(),
        message: format!("{key}: {e}"),
    })?;
    let mut warnings = Vec::new();
    // Measured or hand-made data can reflect and transmit more than
    // arrives: the run uses it as given (the results are then brighter
    // than any real pane), and says where.
    let over = daylight_bsdf::info::non_physical(&b);
    if !over.is_empty() {
        warnings.push(format!(
            "{key} = {}: non-physical, R + T exceeds 1 for {} incident Klems patches ({}); \
             used as given",
            file.display(),
            over.len(),
            over.iter().take(3).cloned().collect::<Vec<_>>().join(", ")
                + if over.len() > 3 { ", ..." } else { "" }
        ));
    }
    // genBSDF's ray-traced files can have forward and backward
    // transmissions from separate runs that disagree; the run evaluates
    // the forward one, and says so, because backward tracers differ.
    let t = daylight_bsdf::reciprocity::reciprocity(&b)[2];
    if t.is_far() {
        warnings.push(format!(
            "{key} = {}: transmission far from reciprocal (mean {:.1}%, max {:.1}%, \
             `daylight bsdf info` lists it); it is evaluated forward, from the exterior \
             into the room, as the three-phase T matrix is; Radiance's backward rtrace \
             and rcontrib can differ by as much",
            file.display(),
            100.0 * t.mean,
            100.0 * t.max
        ));
    }
    Ok(warnings)
}

/// One state name per non-empty line (a CSV's first field), one line per
/// weather time step.
fn read_schedule(
    path: &Path,
    states: &[ShadingState],
    steps: usize,
) -> Result<Vec<usize>, ProjectError> {
    let text = std::fs::read_to_string(path).map_err(|e| ProjectError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut out = Vec::with_capacity(steps);
    for (i, line) in text.lines().enumerate() {
        let name = line.split(',').next().unwrap_or("").trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        let Some(k) = states.iter().position(|s| s.name == name) else {
            return Err(ProjectError::Config {
                path: path.to_path_buf(),
                message: format!(
                    "line {}: unknown shading state {name:?} (states: {})",
                    i + 1,
                    states
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        };
        out.push(k);
    }
    if out.len() != steps {
        return Err(ProjectError::Config {
            path: path.to_path_buf(),
            message: format!(
                "{} states for {steps} weather time steps (one per line)",
                out.len()
            ),
        });
    }
    Ok(out)
}

pub(super) fn bsdf_material<'a>(
    scene: &'a Scene,
    name: &str,
) -> Option<&'a daylight_scene::Primitive> {
    scene
        .primitives
        .iter()
        .rev()
        .find(|m| m.name == name && matches!(m.kind.as_str(), "BSDF" | "aBSDF"))
}

pub(super) fn bsdf_file_of(scene: &Scene, name: &str) -> Option<PathBuf> {
    let m = bsdf_material(scene, name)?;
    if let Some(f) = &m.data_file {
        return Some(f.clone());
    }
    let f = m.strings.get(1)?;
    Some(
        m.location
            .file
            .parent()
            .map(|d| d.join(f))
            .unwrap_or_else(|| PathBuf::from(f)),
    )
}

fn bsdf_up_of(scene: &Scene, name: &str) -> Option<[f64; 3]> {
    let m = bsdf_material(scene, name)?;
    let v: Vec<f64> = m
        .strings
        .get(2..5)?
        .iter()
        .filter_map(|x| x.parse().ok())
        .collect();
    (v.len() == 3).then(|| [v[0], v[1], v[2]])
}

/// In five-phase, a warning for each configured window whose material is
/// not a BSDF: Cds bins the light of BSDF window polygons by patch and
/// applies each state's BSDF in the products; a window of another
/// material (glass) passes the sun as that material, not as its T.
pub(super) fn non_bsdf_warnings(p: &Project, scene: &Scene) -> Vec<String> {
    p.config
        .windows
        .iter()
        .filter(|g| bsdf_material(scene, &g.material).is_none())
        .map(|g| {
            format!(
                "window {}: material {:?} is not a BSDF material, so the five-phase sun \
                 term passes the sun through it as the scene defines it, not through its \
                 states' BSDFs (give the polygons a BSDF material to use them)",
                g.name, g.material
            )
        })
        .collect()
}
