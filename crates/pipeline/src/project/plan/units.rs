//! Plan stage: the work units, each named by the content hash of what it
//! depends on (its cache key), with an estimate of its cost.
//!
//! Skies depend on the weather file and the sky options only; traced
//! matrices on every scene file read (includes too), the senders and the
//! tracing parameters, not on the weather nor on the T of the products;
//! D . S on its two factors' keys.

use std::path::Path;

use daylight_scene::Scene;
use daylight_sky::weather::Weather;
use daylight_sky::SkyOptions;
use daylight_trace::{TraceParams, FULL_BASIS_PATCHES};

use super::super::config::{CachePrecision, Method};
use super::super::{Project, ProjectError};
use super::grids::ReadGrid;
use super::windows::bsdf_file_of;
use super::{hash, hash_from, hasher, read_bytes, GridKind, PlanWindow, SkyKind, Unit, UnitKind};
use crate::backend::Choice;

/// Sensors per tracing unit: units are independent, so a scheduler may
/// spread them over machines.
pub(super) const SENSORS_PER_UNIT: usize = 256;
/// Pixels per tracing unit of a view (a tile of scanlines).
pub(super) const PIXELS_PER_UNIT: usize = 4096;
/// Paths per second on two cores at four bounces, measured on the demo
/// room; only used to print an estimate.
const PATHS_PER_SECOND: f64 = 6e5;
/// Shadow rays per second for sun coefficients (estimate only).
const SUN_RAYS_PER_SECOND: f64 = 4e6;
/// A sky matrix: a fixed part (reading the weather, the solar positions)
/// and a part per patch and time step (the Perez model); estimate only.
const SKY_FIXED_S: f64 = 0.05;
const SKY_S_PER_VALUE: f64 = 2e-7;
/// A product's fixed part (the outputs' files, the T of each state).
const PRODUCT_FIXED_S: f64 = 0.05;
/// A product's part per sender: its traced rows read back from the cache.
const PRODUCT_S_PER_SENDER: f64 = 5e-5;
/// A product's part per sender and hour besides the multiply: the lux,
/// the transposed copy, the .ill.mtx and CSV values, the metrics.
const PRODUCT_S_PER_VALUE: f64 = 2e-6;
/// Multiply-adds per second of the CPU product (f64, RGB: three per
/// value); estimate only.
const MULTIPLY_ADDS_PER_SECOND: f64 = 2e9;
/// Seconds per traced sender besides its paths (its rays made, its rows
/// gathered): what a view of 4096 pixels at 4 paths each costs most.
const TRACE_S_PER_SENDER: f64 = 1e-5;
/// BSDF evaluations per second of the five-phase sun through BSDF
/// materials: each of a sender's paths (up to 1024) to the window is
/// weighted for every sun (trace's sun.rs).
const SUN_BSDF_EVALS_PER_SECOND: f64 = 5e7;

/// Estimated seconds of tracing `paths` paths of at most `bounces`
/// bounces from `senders` senders: a path's cost grows with its bounces,
/// less than in proportion (Russian roulette and the weight limit end
/// most paths early): (2 + bounces) / 6 of a four-bounce path's.
fn trace_cost(paths: f64, bounces: u32, senders: usize) -> f64 {
    paths / PATHS_PER_SECOND * (2.0 + f64::from(bounces)) / 6.0
        + senders as f64 * TRACE_S_PER_SENDER
}

/// Estimated seconds of an `m x k` by `k x n` RGB product on the CPU.
fn multiply_cost(m: usize, k: usize, n: usize) -> f64 {
    3.0 * (m as f64) * (k as f64) * (n as f64) / MULTIPLY_ADDS_PER_SECOND
}

/// What the unit stage needs from the stages before it.
pub(super) struct Builder<'a> {
    pub project: &'a Project,
    pub scene: &'a Scene,
    pub weather_path: &'a Path,
    pub weather: &'a Weather,
    pub sky: &'a SkyOptions,
    pub mf: usize,
    pub params: TraceParams,
    pub method: Method,
    pub tracer_choice: Choice,
    pub windows: &'a [PlanWindow],
    pub grids: &'a [ReadGrid],
    pub suns: &'a [usize],
    pub cache_dir: &'a Path,
}

/// The units, and the tracing parameters of the daylight matrices.
pub(super) struct Units {
    pub units: Vec<Unit>,
    pub dparams: TraceParams,
}

impl Builder<'_> {
    /// Every unit, in an order that respects dependencies: skies, traced
    /// matrices, D . S, products.
    pub fn build(self) -> Result<Units, ProjectError> {
        let Builder {
            project: p,
            scene,
            weather_path,
            weather,
            sky,
            mf,
            params,
            method,
            tracer_choice,
            windows,
            grids,
            suns,
            cache_dir,
        } = self;
        let c = &p.config;
        let two_phase = method == Method::TwoPhase;
        let five = method == Method::FivePhase;
        let mut units = Vec::new();
        let steps = weather.records.len();
        let patches = 144 * mf * mf + 2;
        // Skies depend on the weather file and the sky options only.
        let weather_bytes = read_bytes(weather_path)?;
        let sky_cost = SKY_FIXED_S + (patches * steps) as f64 * SKY_S_PER_VALUE;
        let sky_unit = |kind: SkyKind, opts: &SkyOptions, what: String| {
            let key = hash(&[
                format!("sky v1 {kind:?}").as_bytes(),
                &weather_bytes,
                format!("{opts:?}").as_bytes(),
            ]);
            let mut u = Unit {
                kind: UnitKind::Sky(kind),
                key,
                description: what,
                cached: false,
                estimate_s: sky_cost,
                cost_s: sky_cost,
                paths: 0,
            };
            u.cached = u.cache_file(cache_dir).exists();
            if u.cached {
                u.estimate_s = 0.0;
            }
            u
        };
        units.push(sky_unit(
            SkyKind::Full,
            sky,
            format!(
                "sky matrix: {} ({steps} time steps), Reinhart MF:{mf}, {patches} patches",
                c.site.weather
            ),
        ));

        if five {
            units.push(sky_unit(
                SkyKind::Direct,
                &sky.clone().sun_only(),
                "direct-only sky Sd (the sun spread over its patches)".into(),
            ));
        }

        // Traced matrices depend on every scene file read (includes too), the
        // senders and the tracing parameters; not on the weather nor on the T
        // of the products. Sun coefficients also see the BSDF files of the
        // scene's other BSDF materials (the sun is traced through them) and
        // the windows (their patches are Cds's bins).
        // Paths enter the keys relative to the config's folder, so that the
        // cache is found whichever folder `daylight run` starts in.
        let mut scene_bytes = Vec::new();
        for f in &scene.files {
            let named = f.strip_prefix(&p.dir).unwrap_or(f);
            scene_bytes.extend_from_slice(named.display().to_string().as_bytes());
            scene_bytes.extend_from_slice(&read_bytes(f)?);
        }
        // The windows' own BSDF materials are not traced through (Cds keeps
        // their light per patch; T comes from the config), so only the other
        // BSDF materials' files enter the keys.
        let window_prims: std::collections::HashSet<u32> = windows
            .iter()
            .flat_map(|w| w.window.primitives().iter().copied())
            .collect();
        let mut material_bytes = Vec::new();
        for (mi, m) in scene.primitives.iter().enumerate() {
            let of_window = scene
                .primitives
                .iter()
                .enumerate()
                .any(|(i, q)| q.modifier_ref == Some(mi) && window_prims.contains(&(i as u32)));
            if m.kind != "BSDF" || of_window {
                continue;
            }
            if let Some(f) = bsdf_file_of(scene, &m.name) {
                material_bytes.extend_from_slice(&read_bytes(&f)?);
            }
        }
        let window_text: String = windows
            .iter()
            .map(|w| format!("{:?} {:?};", w.window.primitives(), w.window.frame()))
            .collect();
        let sun_text = format!("{suns:?}");
        let has_bsdf = scene.primitives.iter().any(|m| m.kind == "BSDF");
        // A grid's units share the leading parts of their keys (the scene,
        // the sensor file): hashed once per grid and kind, each unit's key
        // goes on from a copy of that state (the same key as hashing every
        // part; a 1,000,000-sensor file is not hashed 12,000 times).
        let mut push_traced = |kind: UnitKind,
                               prefix: &blake3::Hasher,
                               rest: &[&[u8]],
                               description: String,
                               cost: f64,
                               paths: u64| {
            let key = hash_from(prefix, rest);
            let mut u = Unit {
                kind,
                key,
                description,
                cached: false,
                estimate_s: cost,
                cost_s: cost,
                paths,
            };
            u.cached = u.cache_file(cache_dir).exists();
            if u.cached {
                u.estimate_s = 0.0;
            }
            units.push(u);
        };
        for (
            gi,
            ReadGrid {
                grid: g,
                key_bytes: bytes,
                ..
            },
        ) in grids.iter().enumerate()
        {
            let per_unit = match g.kind {
                GridKind::Sensors | GridKind::ViewRays { .. } => SENSORS_PER_UNIT,
                GridKind::View { .. } => PIXELS_PER_UNIT,
            };
            let gp = g.params;
            // Half-precision rows are other values: their own keys (the
            // float keys are as before).
            let param_text = format!(
                "{gp:?} mf {mf} tracer {tracer_choice:?}{}",
                if c.simulation.cache_precision == CachePrecision::Half {
                    " cache half"
                } else {
                    ""
                }
            );
            let dc_prefix = hasher(&[b"dc v1", &scene_bytes, bytes]);
            let v_prefix = hasher(&[b"v v1", &scene_bytes, bytes]);
            let vd_prefix = hasher(&[b"vd v1", &scene_bytes, bytes]);
            let cds_prefix = hasher(&[
                b"cds v2 per window patch",
                &scene_bytes,
                &material_bytes,
                bytes,
            ]);
            let dsky_prefix = hasher(&[b"dsky v1", &scene_bytes, bytes]);
            for start in (0..g.senders.len()).step_by(per_unit) {
                let end = (start + per_unit).min(g.senders.len());
                let range = format!("{start}..{end}");
                if matches!(g.kind, GridKind::ViewRays { .. }) {
                    // The sky seen directly: dcglare's direct matrix.
                    let paths = (end - start) as f64 * gp.samples as f64;
                    push_traced(
                        UnitKind::DirectSky {
                            grid: gi,
                            senders: start..end,
                        },
                        &dsky_prefix,
                        &[range.as_bytes(), param_text.as_bytes()],
                        format!(
                            "direct sky {} {start}..{end}: black room, one bounce, {patches} patches",
                            g.name
                        ),
                        paths / PATHS_PER_SECOND / 4.0,
                        paths as u64,
                    );
                }
                let paths = (end - start) as f64 * gp.samples as f64;
                let what = |m: &str| {
                    format!(
                        "{m} {} {start}..{end}: {} paths each, -ab {} -lw {}",
                        g.name, gp.samples, gp.bounces, gp.weight_limit
                    )
                };
                if two_phase {
                    push_traced(
                        UnitKind::Dc {
                            grid: gi,
                            senders: start..end,
                        },
                        &dc_prefix,
                        &[range.as_bytes(), param_text.as_bytes()],
                        what("DC"),
                        trace_cost(paths, gp.bounces, end - start),
                        paths as u64,
                    );
                    continue;
                }
                push_traced(
                    UnitKind::View {
                        grid: gi,
                        senders: start..end,
                        direct: false,
                    },
                    &v_prefix,
                    &[
                        range.as_bytes(),
                        param_text.as_bytes(),
                        window_text.as_bytes(),
                    ],
                    what("V"),
                    trace_cost(paths, gp.bounces, end - start),
                    paths as u64,
                );
                if five {
                    push_traced(
                        UnitKind::View {
                            grid: gi,
                            senders: start..end,
                            direct: true,
                        },
                        &vd_prefix,
                        &[
                            range.as_bytes(),
                            param_text.as_bytes(),
                            window_text.as_bytes(),
                        ],
                        format!("Vd {} {start}..{end}: black room, one bounce", g.name),
                        trace_cost(paths / 4.0, 4, end - start),
                        paths as u64,
                    );
                    push_traced(
                        UnitKind::Sun {
                            grid: gi,
                            senders: start..end,
                        },
                        &cds_prefix,
                        &[
                            range.as_bytes(),
                            param_text.as_bytes(),
                            sun_text.as_bytes(),
                            window_text.as_bytes(),
                        ],
                        format!("Cds {} {start}..{end}: {} suns", g.name, suns.len()),
                        (end - start) as f64 * suns.len() as f64 / SUN_RAYS_PER_SECOND
                            + if has_bsdf {
                                ((end - start) * suns.len()) as f64
                                    * f64::from(gp.samples.clamp(1, 1024))
                                    / SUN_BSDF_EVALS_PER_SECOND
                            } else {
                                0.0
                            },
                        // A shadow ray per sender and sun, and through BSDF
                        // materials up to 1024 paths per sender (trace's sun.rs).
                        ((end - start) * suns.len()) as u64
                            + if has_bsdf {
                                ((end - start) as u64) * u64::from(gp.samples.clamp(1, 1024))
                            } else {
                                0
                            },
                    );
                }
            }
        }
        let dparams = TraceParams {
            bounces: params.bounces.min(2),
            samples: (params.samples / 8).clamp(256, 4000),
            ..params
        };
        for (wi, w) in windows.iter().enumerate() {
            let text = format!("{dparams:?} mf {mf} {wi} {window_text} tracer {tracer_choice:?}");
            push_traced(
                UnitKind::Daylight {
                    window: wi,
                    direct: false,
                },
                &hasher(&[]),
                &[b"d v1", &scene_bytes, text.as_bytes()],
                format!(
                    "D {}: {FULL_BASIS_PATCHES} patches x {} paths, -ab {}",
                    w.window.name(),
                    dparams.samples,
                    dparams.bounces
                ),
                trace_cost(
                    FULL_BASIS_PATCHES as f64 * dparams.samples as f64,
                    dparams.bounces,
                    0,
                ),
                FULL_BASIS_PATCHES as u64 * u64::from(dparams.samples),
            );
            if five {
                push_traced(
                    UnitKind::Daylight {
                        window: wi,
                        direct: true,
                    },
                    &hasher(&[]),
                    &[b"dd v1", &scene_bytes, text.as_bytes()],
                    format!("Dd {}: black outside", w.window.name()),
                    trace_cost(
                        FULL_BASIS_PATCHES as f64 * dparams.samples as f64 / 4.0,
                        4,
                        0,
                    ),
                    FULL_BASIS_PATCHES as u64 * u64::from(dparams.samples),
                );
            }
        }
        // D . S and Dd . Sd of each window: keyed by their two factors' keys.
        let key_of = |units: &[Unit], k: &UnitKind| {
            units
                .iter()
                .find(|u| u.kind == *k)
                .map(|u| u.key.clone())
                .unwrap_or_default()
        };
        for (wi, w) in windows.iter().enumerate() {
            for direct in [false, true] {
                if direct && !five {
                    continue;
                }
                let d = key_of(&units, &UnitKind::Daylight { window: wi, direct });
                let sky_kind = if direct {
                    SkyKind::Direct
                } else {
                    SkyKind::Full
                };
                let s = key_of(&units, &UnitKind::Sky(sky_kind));
                let key = hash(&[b"ds v1", d.as_bytes(), s.as_bytes()]);
                let ds_cost = multiply_cost(FULL_BASIS_PATCHES, patches, steps);
                let mut u = Unit {
                    kind: UnitKind::DaylightSky { window: wi, direct },
                    key,
                    description: format!(
                        "{} {}: the sky through the daylight matrix, {FULL_BASIS_PATCHES} x {steps}",
                        if direct { "Dd . Sd" } else { "D . S" },
                        w.window.name()
                    ),
                    cached: false,
                    estimate_s: ds_cost,
                    cost_s: ds_cost,
                    paths: 0,
                };
                u.cached = u.cache_file(cache_dir).exists();
                if u.cached {
                    u.estimate_s = 0.0;
                }
                units.push(u);
            }
        }
        let lit_steps = weather
            .records
            .iter()
            .filter(|r| r.direct + r.diffuse > 0.0)
            .count();
        for (gi, ReadGrid { grid: g, .. }) in grids.iter().enumerate() {
            let what = match &g.kind {
                GridKind::Sensors => format!("annual illuminance {}", g.name),
                GridKind::View { hours, .. } => {
                    format!("{} images of view {}", hours.len(), g.name)
                }
                GridKind::ViewRays { hours, .. } => {
                    format!(
                        "imageless glare of {} view rays {}, {} hours",
                        g.senders.len(),
                        g.name,
                        hours.len()
                    )
                }
            };
            let formula = match method {
                Method::TwoPhase => format!(
                    "DC({} x {patches}) . S({patches} x {steps})",
                    g.senders.len()
                ),
                Method::ThreePhase => format!("V T D S over {} window(s)", windows.len()),
                _ => "V T D S - Vd T Dd Sd + Cds Ssun".to_string(),
            };
            // The products' inner dimension: the sky's patches, or 145 per
            // window and term; the five-phase sun gather is one value per
            // Cds row and hour (about a row per sensor, more through BSDFs).
            let inner = match method {
                Method::TwoPhase => patches,
                Method::ThreePhase => FULL_BASIS_PATCHES * windows.len(),
                _ => 2 * FULL_BASIS_PATCHES * windows.len() + 1,
            };
            // A view's products are its images' hours only.
            let hours = match &g.kind {
                GridKind::Sensors => lit_steps,
                GridKind::View { hours, .. } | GridKind::ViewRays { hours, .. } => hours.len(),
            };
            let n = g.senders.len();
            let product_cost = PRODUCT_FIXED_S
                + n as f64 * PRODUCT_S_PER_SENDER
                + (n * hours) as f64 * PRODUCT_S_PER_VALUE
                + multiply_cost(n, inner, hours);
            units.push(Unit {
                kind: UnitKind::Product { grid: gi },
                key: hash(&[b"product v1", g.name.as_bytes()]),
                description: format!("{what}: {formula}, night hours skipped"),
                cached: false,
                estimate_s: product_cost,
                cost_s: product_cost,
                paths: 0,
            });
        }
        Ok(Units { units, dparams })
    }
}
