//! The configuration file, stage one: raw serde structs that only check
//! shape. Unknown keys are errors (`deny_unknown_fields`), reported by
//! toml with their line and column.

use serde::Deserialize;

/// A whole `daylight.toml`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Site and weather.
    pub site: Site,
    /// The scene files.
    pub scene: SceneFiles,
    /// Sensor grids.
    #[serde(default)]
    pub sensors: Vec<SensorGrid>,
    /// Method, accuracy, backend.
    #[serde(default)]
    pub simulation: Simulation,
    /// Where results go.
    #[serde(default)]
    pub output: Output,
}

/// `[site]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// An EPW, Radiance .wea or TMY3 CSV file (relative to the config file).
    pub weather: String,
    /// Ground reflectance (R, G, B).
    #[serde(default = "default_ground")]
    pub ground_reflectance: [f32; 3],
    /// Site rotation in degrees (gendaymtx -r).
    #[serde(default)]
    pub rotation: f64,
}

fn default_ground() -> [f32; 3] {
    [0.2; 3]
}

/// `[scene]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFiles {
    /// Radiance scene and material files, in order.
    pub files: Vec<String>,
}

/// One `[[sensors]]` grid.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorGrid {
    /// Name, used for output files.
    pub name: String,
    /// A .pts file: x y z dx dy dz per line.
    pub file: String,
}

/// `[simulation]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// auto | two-phase | three-phase | five-phase.
    #[serde(default)]
    pub method: Method,
    /// draft | standard | high.
    #[serde(default)]
    pub preset: Preset,
    /// Diffuse bounces (-ab), overriding the preset.
    pub bounces: Option<u32>,
    /// Paths per sensor (-ad), overriding the preset.
    pub samples: Option<u32>,
    /// Russian-roulette weight limit (-lw), overriding the preset.
    pub weight_limit: Option<f64>,
    /// Reinhart sky subdivision MF:n, overriding the preset.
    pub sky_subdivision: Option<usize>,
    /// Random seed.
    pub seed: Option<u64>,
    /// auto | gpu | cpu.
    #[serde(default)]
    pub backend: BackendName,
}

/// The method.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The cheapest method the scene and outputs allow.
    #[default]
    Auto,
    /// Daylight coefficients.
    TwoPhase,
    /// View, transmission, daylight matrices.
    ThreePhase,
    /// Three-phase plus the direct sun resolved.
    FivePhase,
}

impl Method {
    /// The name as written in the config file.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::TwoPhase => "two-phase",
            Method::ThreePhase => "three-phase",
            Method::FivePhase => "five-phase",
        }
    }
}

/// Accuracy presets.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Quick looks.
    Draft,
    /// Design decisions.
    #[default]
    Standard,
    /// Reports and references.
    High,
}

/// Backend names as written in the file.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BackendName {
    /// GPU if present.
    #[default]
    Auto,
    /// GPU or fail.
    Gpu,
    /// CPU.
    Cpu,
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Results folder (relative to the config file).
    #[serde(default = "default_dir")]
    pub dir: String,
}

impl Default for Output {
    fn default() -> Self {
        Output { dir: default_dir() }
    }
}

fn default_dir() -> String {
    "results".into()
}
