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
    /// Window groups with their BSDF data and shading states.
    #[serde(default)]
    pub windows: Vec<WindowGroup>,
    /// Views whose luminance images are written for chosen hours.
    #[serde(default)]
    pub views: Vec<ViewSpec>,
    /// View-ray grids: imageless annual glare per position and direction.
    #[serde(default)]
    pub view_rays: Vec<ViewRays>,
    /// Method, accuracy, backend.
    #[serde(default)]
    pub simulation: Simulation,
    /// Where results go.
    #[serde(default)]
    pub output: Output,
    /// Annual metrics and compliance computed by the run (none without).
    pub metrics: Option<Metrics>,
    /// Point-in-time studies: one moment's sky (CIE or Perez), the
    /// illuminance at the grids, images of the views, daylight factors.
    #[serde(default)]
    pub point_in_time: Vec<PointInTime>,
}

pub use super::point_in_time::{MomentSky, PointInTime};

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
    /// Accept an EPW whose records do not cover the period its header
    /// declares (a truncated file, or a part of a year on purpose); the
    /// results then cover only those records. Off by default: such a
    /// file is refused, because its results are not annual ones.
    #[serde(default)]
    pub partial_weather: bool,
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
    /// The length unit of the scene, sensor and view files (default
    /// metres): generated grids' spacing, height and margin are in it,
    /// and every printed area is converted from it to m2.
    #[serde(default)]
    pub units: LengthUnit,
}

/// `scene.units`: the length unit of the scene's files.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Metres.
    #[default]
    M,
    /// Feet (0.3048 m).
    Ft,
    /// Millimetres.
    Mm,
    /// Inches (0.0254 m).
    In,
}

impl LengthUnit {
    /// Metres in one unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Ft => 0.3048,
            LengthUnit::Mm => 0.001,
            LengthUnit::In => 0.0254,
        }
    }

    /// Square metres in one unit squared: the factor from the scene's
    /// areas to m2.
    pub fn square_metres(self) -> f64 {
        self.metres() * self.metres()
    }

    /// The name as written in the config file.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::M => "m",
            LengthUnit::Ft => "ft",
            LengthUnit::Mm => "mm",
            LengthUnit::In => "in",
        }
    }
}

/// One `[[sensors]]` grid: a `.pts` file, or a grid generated over the
/// scene's floor polygons (`from`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorGrid {
    /// Name, used for output files (default for a generated grid: its
    /// `from`).
    pub name: Option<String>,
    /// A .pts file: x y z dx dy dz per line.
    pub file: Option<String>,
    /// The polygons to lay a grid over, instead of `file`: every polygon
    /// whose identifier, modifier or material is this name.
    pub from: Option<String>,
    /// A generated grid's point spacing, in the scene's units.
    pub spacing: Option<f64>,
    /// A generated grid's height above the floor, along its normal turned
    /// up, in the scene's units.
    pub height: Option<f64>,
    /// A generated grid's distance kept from the floor polygon's edges, in
    /// the scene's units (0).
    #[serde(default)]
    pub margin: f64,
    /// Floor area of each sensor's cell (m2, whatever `scene.units`), the
    /// same for all: the weight of a sensor in the metrics that are shares
    /// of area. A generated grid's cells are `spacing²`, converted to m2.
    pub area: Option<f64>,
    /// A file of one cell area per sensor (m2, one per line, in the .pts
    /// order), instead of `area`.
    pub areas: Option<String>,
}

impl SensorGrid {
    /// The grid's name: `name`, else `from` (the validation stage refuses
    /// a grid with neither).
    pub fn name(&self) -> &str {
        self.name
            .as_deref()
            .or(self.from.as_deref())
            .unwrap_or_default()
    }
}

/// A window group: the polygons of one scene material, the BSDF data used
/// as T in the products, and optional shading states chosen per hour.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowGroup {
    /// The group's name.
    pub name: String,
    /// The scene material of its polygons.
    pub material: String,
    /// WINDOW XML for T (default: the material's own file, for a BSDF
    /// material).
    pub bsdf: Option<String>,
    /// Up vector of the Klems frame (default: the BSDF material's, or +Z).
    pub up: Option<[f64; 3]>,
    /// Shading states, each with its own BSDF; `schedule` picks one per
    /// time step.
    #[serde(default)]
    pub states: Vec<ShadingState>,
    /// A file with one state name per weather time step.
    pub schedule: Option<String>,
}

/// One shading state of a window group.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadingState {
    /// Its name, as the schedule writes it.
    pub name: String,
    /// Its WINDOW XML.
    pub bsdf: String,
}

/// A view: images of chosen hours.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// The view's name (images are named after it).
    pub name: String,
    /// A Radiance view file (.vf).
    pub file: String,
    /// Image size in pixels, x and y.
    #[serde(default = "default_resolution")]
    pub resolution: [usize; 2],
    /// The hours computed: `"all"`, `"daylit"`, `"occupied"`, one
    /// `"month/day hour"` (hour as in the weather file, e.g. "6/21 12"),
    /// a range (`"6/21 8-18"`, `"1/1-12/31 9,12,15"`), or a list of them.
    #[serde(default)]
    pub hours: Hours,
    /// Write an image per hour (default); `false` writes only the hourly
    /// table (eye illuminance, DGP, luminance statistics).
    #[serde(default = "yes")]
    pub images: bool,
    /// Image format: hdr or exr.
    #[serde(default)]
    pub format: ImageFormat,
    /// Paths per pixel (default: the preset's samples / 256, at least 4).
    pub samples: Option<u32>,
    /// Pixel jitter, 0 to 1 (as `vwrays -pj`): each pixel's paths start at
    /// stratified positions inside it, each moved at random by up to this
    /// share of its stratum; 0 (the default) traces pixel centres.
    #[serde(default)]
    pub jitter: f64,
}

/// A grid of view rays (`[[view_rays]]`): annual glare without images,
/// as Radiance's dcglare computes it, for each position and direction.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewRays {
    /// The grid's name (its outputs are named after it).
    pub name: String,
    /// Positions and unit view directions, `x y z dx dy dz` a line.
    pub file: String,
    /// The views' up direction (default +z).
    #[serde(default = "default_up")]
    pub up: [f64; 3],
    /// The hours computed (the forms of `[[views]] hours`; default
    /// "daylit"). Hours not computed count as free of glare.
    #[serde(default = "default_ray_hours")]
    pub hours: Hours,
    /// Glare source luminance threshold, cd/m2 (dcglare's `-l`; 2000).
    #[serde(default = "default_glare_threshold")]
    pub threshold: f64,
    /// The glare autonomy a ray needs to count in the spatial glare
    /// autonomy (0.95).
    #[serde(default = "default_autonomy_target")]
    pub autonomy_target: f64,
}

fn default_up() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

fn default_ray_hours() -> Hours {
    Hours::One("daylit".into())
}

fn default_glare_threshold() -> f64 {
    2000.0
}

fn default_autonomy_target() -> f64 {
    0.95
}

/// A view's `hours`: one spec or a list of them.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Hours {
    /// No hours (the default): the view is traced, nothing is written.
    #[default]
    None,
    /// One spec, e.g. "daylit".
    One(String),
    /// A list of specs whose hours are joined.
    Many(Vec<String>),
}

impl Hours {
    /// The specs, as a list.
    pub fn specs(&self) -> Vec<String> {
        match self {
            Hours::None => Vec::new(),
            Hours::One(s) => vec![s.clone()],
            Hours::Many(v) => v.clone(),
        }
    }
}

fn yes() -> bool {
    true
}

fn default_resolution() -> [usize; 2] {
    [128, 128]
}

/// Image file formats.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ImageFormat {
    /// Radiance RGBE (.hdr).
    #[default]
    Hdr,
    /// OpenEXR (.exr), 32-bit float.
    Exr,
    /// OpenEXR (.exr), 16-bit half float (`"exr-half"`): half the size,
    /// a relative rounding of 2^-11, up to 65504 (brighter pixels, the
    /// sun's disc, clip there).
    #[serde(rename = "exr-half")]
    ExrHalf,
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
    /// The tracer: cpu (default), gpu or auto.
    pub tracer: Option<BackendName>,
    /// How the five-phase sun term sees a window's BSDF: exact (default)
    /// or klems.
    #[serde(default)]
    pub sun_bsdf: SunBsdf,
    /// The most memory a run may use, in GB (10^9 bytes): the plan
    /// estimates every stage's peak, sizes the products' blocks of sensors
    /// to fit, and refuses a run that would not fit.
    /// Default: a third of this machine's physical memory.
    pub max_memory_gb: Option<f64>,
    /// Sensors per block of the products (the annual multiply, metrics and
    /// outputs run a block at a time). Default: the most that
    /// `max_memory_gb` allows. Each sensor's results are the same, bit for
    /// bit, whatever the block size; only memory and time change.
    pub block_sensors: Option<usize>,
    /// Hours per chunk of a view's products (default: the most whose
    /// pictures fit in `max_memory_gb`).
    pub view_chunk_hours: Option<usize>,
    /// Pixels per band of a view's products (default: the most that fit
    /// beside a chunk's pictures).
    pub view_band_pixels: Option<usize>,
    /// The precision of the grids' traced coefficients (DC, V, Vd, Cds) in
    /// the cache: float (default) or half (16-bit bfloat16: half the
    /// cache, a relative rounding of at most 2^-8 = 0.4% per coefficient,
    /// far below the Monte Carlo noise; README, "Large grids").
    #[serde(default)]
    pub cache_precision: CachePrecision,
}

/// `simulation.cache_precision`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CachePrecision {
    /// 32-bit floats, as Radiance writes them.
    #[default]
    Float,
    /// 16-bit floats (matrix `FORMAT=bfloat16`).
    Half,
}

/// The BSDF of the five-phase sun term (`simulation.sun_bsdf`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SunBsdf {
    /// The BSDF at the sun's own direction (a tensor tree's full
    /// resolution for the incident direction).
    #[default]
    Exact,
    /// The BSDF's Klems conversion, the sun's direction read as its Klems
    /// patch (what a Klems file gives anyway): the study's comparison of
    /// Klems against tensor trees for the sun.
    Klems,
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
    /// Resolve the direct sun (five-phase): for ASE, glare and sun patches.
    #[serde(default)]
    pub direct_sun: bool,
    /// The per-hour CSV of each sensor grid (`<grid>.ill.csv`): auto
    /// (default: written for grids of at most [`CSV_AUTO_MAX_SENSORS`]
    /// sensors, with a notice for larger ones), always, or never. The
    /// binary `<grid>.ill.mtx` holds the same values.
    #[serde(default)]
    pub csv: CsvOutput,
    /// `daylight` (the default) or `honeybee`: also the results folder
    /// honeybee-radiance-postprocess reads.
    #[serde(default)]
    pub layout: OutputLayout,
}

/// The largest grid whose CSV `output.csv = "auto"` writes: 10,000
/// sensors is 10,003 columns by 8,760 rows, about 0.4 GB of text, already
/// more than a spreadsheet opens.
pub const CSV_AUTO_MAX_SENSORS: usize = 10_000;

/// When the per-hour CSV of a sensor grid is written (`output.csv`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum CsvOutput {
    /// For grids of at most [`CSV_AUTO_MAX_SENSORS`] sensors.
    #[default]
    Auto,
    /// For every grid.
    Always,
    /// For no grid.
    Never,
}

impl CsvOutput {
    /// Whether a grid of `sensors` sensors gets its CSV.
    pub fn writes(self, sensors: usize) -> bool {
        match self {
            CsvOutput::Auto => sensors <= CSV_AUTO_MAX_SENSORS,
            CsvOutput::Always => true,
            CsvOutput::Never => false,
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            dir: default_dir(),
            direct_sun: false,
            csv: CsvOutput::Auto,
            layout: OutputLayout::Daylight,
        }
    }
}

/// `output.layout`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OutputLayout {
    /// Our own files only.
    #[default]
    Daylight,
    /// Also grids_info.json, sun-up-hours.txt, study_info.json,
    /// grid_states.json, dynamic_schedule.json and
    /// `<window>/<state>/{total,direct}/<grid>.npy`, as honeybee-radiance
    /// writes them.
    Honeybee,
}

/// `[metrics]`: what the run computes from the sensor grids' illuminance.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metrics {
    /// Occupied clock hours `[start, end)` of every day (default 8 to 18,
    /// LM-83's). Ignored with `occupancy_file`.
    #[serde(default = "default_occupancy")]
    pub occupancy: [u32; 2],
    /// A file of one 0/1 value per weather time step.
    pub occupancy_file: Option<String>,
    /// DA, cDA and sDA illuminance, lux (300).
    #[serde(default = "default_da")]
    pub da: f64,
    /// UDI bounds, lux ([100, 3000]).
    #[serde(default = "default_udi")]
    pub udi: [f64; 2],
    /// sDA: the fraction of occupied hours at `da` or more (0.5).
    #[serde(default = "default_sda_fraction")]
    pub sda_fraction: f64,
    /// ASE direct-sun illuminance, lux (1000).
    #[serde(default = "default_ase_lux")]
    pub ase_lux: f64,
    /// ASE: the occupied hours a sensor may reach `ase_lux` (250).
    #[serde(default = "default_ase_hours")]
    pub ase_hours: usize,
    /// `scheduled` (default: the windows' own states) or `lm83`: the blinds
    /// operated as IES LM-83 prescribes (needs `output.direct_sun`).
    #[serde(default)]
    pub blinds: BlindsMode,
    /// LEED v4.1 Daylight Option 1 points.
    #[serde(default)]
    pub leed: bool,
    /// EN 17037 daylight provision levels.
    #[serde(default)]
    pub en17037: bool,
    /// EN 17037's daylight hours as a file of 0/1 values, one per weather
    /// time step (default: the half of the steps with the highest diffuse
    /// horizontal irradiance).
    pub daylight_hours: Option<String>,
    /// The sensor whose illuminance gets a temporal map (0).
    #[serde(default)]
    pub temporal_sensor: usize,
    /// Daylight factors under the CIE overcast sky at every sensor grid
    /// (the point-in-time study `daylight-factor`).
    #[serde(default)]
    pub daylight_factor: bool,
}

/// `metrics.blinds`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum BlindsMode {
    /// Each window group in the states its schedule gives.
    #[default]
    Scheduled,
    /// IES LM-83: a group's blinds close (its second state) when more than
    /// 2% of the grid gets at least 1000 lux of direct sun.
    Lm83,
}

fn default_occupancy() -> [u32; 2] {
    [8, 18]
}
fn default_da() -> f64 {
    300.0
}
fn default_udi() -> [f64; 2] {
    [100.0, 3000.0]
}
fn default_sda_fraction() -> f64 {
    0.5
}
fn default_ase_lux() -> f64 {
    1000.0
}
fn default_ase_hours() -> usize {
    250
}

fn default_dir() -> String {
    "results".into()
}
