//! Plan stage one: the tracing settings from the preset and its overrides,
//! the sky options, and the method with the reason it was chosen.

use daylight_sky::SkyOptions;
use daylight_trace::TraceParams;

use super::super::config::{BackendName, Method, Preset, Simulation, Site};
use super::super::{Project, ProjectError};
use super::MethodChoice;
use crate::backend::Choice;

/// The tracing parameters and sky subdivision of a run.
pub(super) struct Settings {
    /// Tracing parameters of the sensor grids.
    pub params: TraceParams,
    /// Reinhart sky subdivision MF:n.
    pub mf: usize,
}

impl Settings {
    /// The preset's settings with the `[simulation]` overrides.
    pub fn of(sim: &Simulation) -> Settings {
        // Presets from the accuracy study's Pareto fronts (benches/results/
        // accuracy-office.md, accuracy-demo-room.md): draft is the point
        // ad1024 (-ab 4 costs what -ab 2 does at 1024 samples, with a
        // fraction of its error); standard and high take the two moves the
        // office's front rewards most, more bounces (-ab 6) and a finer
        // sky (MF 2, 4).
        let (ab, ad, mf) = match sim.preset {
            Preset::Draft => (4, 1024, 1),
            Preset::Standard => (6, 8192, 2),
            Preset::High => (6, 65536, 4),
        };
        Settings {
            params: TraceParams {
                bounces: sim.bounces.unwrap_or(ab),
                samples: sim.samples.unwrap_or(ad),
                weight_limit: sim.weight_limit.unwrap_or(1e-4),
                seed: sim.seed.unwrap_or(1),
                black: false,
            },
            mf: sim.sky_subdivision.unwrap_or(mf),
        }
    }

    /// The sky matrices' options: this subdivision, the site's rotation
    /// and ground.
    pub fn sky(&self, site: &Site) -> SkyOptions {
        SkyOptions {
            subdivision: self.mf,
            rotation_deg: site.rotation,
            ground_reflectance: site.ground_reflectance,
            ..SkyOptions::default()
        }
    }
}

/// The method for a project with `windows` window groups, and why; notes
/// on what an output asked for that the method already holds.
pub(super) fn choose_method(
    p: &Project,
    windows: usize,
    notes: &mut Vec<String>,
) -> Result<MethodChoice, ProjectError> {
    let c = &p.config;
    let pick = |method: Method, reason: String| MethodChoice { method, reason };
    Ok(
        match (c.simulation.method, windows == 0, c.output.direct_sun) {
            (Method::Auto, true, sun) | (Method::TwoPhase, true, sun) => {
                if sun {
                    notes.push(
                        "output.direct_sun: without window groups the daylight coefficients \
                         already hold the sun (spread over its four nearest patches)"
                            .into(),
                    );
                }
                pick(
                    Method::TwoPhase,
                    "no window has a BSDF material: daylight coefficients (DC . S)".to_string(),
                )
            }
            (Method::TwoPhase, false, _) => pick(
                Method::TwoPhase,
                "method = \"two-phase\": daylight coefficients traced through the BSDF materials"
                    .to_string(),
            ),
            (Method::Auto, false, false) | (Method::ThreePhase, false, _) => pick(
                Method::ThreePhase,
                format!(
                    "{windows} window group(s) with BSDF data and no output needing the direct sun: V . T . D . S"
                ),
            ),
            (Method::Auto, false, true) | (Method::FivePhase, false, _) => pick(
                Method::FivePhase,
                "window groups with BSDF data and the direct sun resolved: \
                 V T D S - Vd T Dd Sd + Cds Ssun"
                    .to_string(),
            ),
            (m, true, _) => {
                return Err(ProjectError::Config {
                    path: p.path.clone(),
                    message: format!(
                        "method = \"{}\" needs window groups (a BSDF material on window polygons, or [[windows]]); the scene has none",
                        m.name()
                    ),
                })
            }
        },
    )
}

/// The backend choice a config name stands for.
pub(super) fn choice(b: BackendName) -> Choice {
    match b {
        BackendName::Auto => Choice::Auto,
        BackendName::Gpu => Choice::Gpu,
        BackendName::Cpu => Choice::Cpu,
    }
}
