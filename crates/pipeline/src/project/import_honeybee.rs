//! `daylight import honeybee`: a project configuration from a honeybee-radiance
//! model folder, as `honeybee-radiance translate model-to-rad-folder` writes it.
//!
//! The folder's layout is honeybee-radiance-folder's default (`model/folder.cfg`):
//!
//! - `model/scene/*.mat`, `*.rad`: the static scene (`*.blk`, the black-out
//!   copies, are not read);
//! - `model/aperture/*.mat`, `*.rad`: static apertures;
//! - `model/aperture_group/states.json`: per aperture group, its states, each
//!   with a `default` .rad (its geometry and modifier) and a `tmtx` (its
//!   BSDF, under `model/bsdf/`);
//! - `model/grid/_info.json` with one `<full_id>.pts` per grid;
//! - `model/view/_info.json` with one `<full_id>.vf` per view.
//!
//! A daylight window group is the polygons of one BSDF material whose BSDF
//! each state swaps, so every state of an aperture group must name a BSDF
//! (`tmtx`); the first such state's `default` file gives the group's
//! polygons and material. Groups with several states are operated as IES
//! LM-83 prescribes (`metrics.blinds = "lm83"`, the first state open, the
//! second closed). Every file named is checked before the
//! configuration is written: a missing one is an error naming the file that
//! names it and the key. Paths in the configuration are relative to the
//! folder, where it is written, because honeybee's scene files name their
//! BSDFs relative to the folder root (found there as Radiance finds them,
//! [`daylight_scene::SearchPath`]).

use std::path::{Path, PathBuf};

/// What can go wrong reading a honeybee model folder.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file or folder could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The folder is not a honeybee model folder.
    #[error("{folder} is not a honeybee-radiance model folder: {path} does not exist")]
    NotAModelFolder {
        /// The folder given.
        folder: PathBuf,
        /// The file it lacks.
        path: PathBuf,
    },
    /// A JSON file that does not parse, or lacks a key.
    #[error("{path}: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the key).
        message: String,
    },
    /// A file named in the folder's JSON that does not exist.
    #[error("{file}: {key} names {name:?}, but {missing} does not exist")]
    MissingFile {
        /// The file that names it.
        file: PathBuf,
        /// The key that names it, e.g. `group_0[1].tmtx`.
        key: String,
        /// The name as written.
        name: String,
        /// Where it was looked for.
        missing: PathBuf,
    },
    /// An aperture-group state without a BSDF (a `glass` state, say).
    #[error(
        "{file}: {key} has no tmtx (BSDF): daylight's window groups need a Klems BSDF for \
         every state (give the state a BSDF modifier in honeybee)"
    )]
    StateWithoutBsdf {
        /// states.json.
        file: PathBuf,
        /// The state's key, e.g. `group_0[0]`.
        key: String,
    },
    /// A state's geometry file without a BSDF material.
    #[error("{file} ({key}): no BSDF material in it for the window group's polygons")]
    NoBsdfMaterial {
        /// The .rad file.
        file: PathBuf,
        /// The states.json key naming it.
        key: String,
    },
    /// Writing the configuration failed.
    #[error("{0}")]
    Write(#[from] crate::files::FileError),
    /// A state's geometry file that does not parse.
    #[error("{0}")]
    Scene(#[from] daylight_scene::SceneError),
    /// The configuration would be written outside the model folder.
    #[error(
        "{out}: the configuration must be written into the model folder {folder} (its scene \
         files name BSDFs relative to the folder's root)"
    )]
    OutsideFolder {
        /// The configuration asked for.
        out: PathBuf,
        /// The model folder.
        folder: PathBuf,
    },
}

/// A configuration made from a honeybee model folder.
#[derive(Clone, Debug)]
pub struct HoneybeeImport {
    /// The TOML text of the configuration (paths relative to the folder).
    pub config: String,
    /// What the folder holds that is not imported (IES luminaires,
    /// interior aperture groups, dynamic scene geometry), one line each.
    pub notes: Vec<String>,
    /// Scene files made for the configuration, as (path relative to the
    /// folder, text): each aperture group's polygons turned to face into
    /// the room (`daylight/<group>.rad`).
    pub files: Vec<(String, String)>,
}

/// Reads the honeybee model folder `folder` and makes the configuration of
/// a project at its root, with `weather` as `site.weather` (as written).
pub fn import_honeybee(folder: &Path, weather: &str) -> Result<HoneybeeImport, ImportError> {
    let model = folder.join("model");
    let cfg = model.join("folder.cfg");
    if !cfg.is_file() {
        return Err(ImportError::NotAModelFolder {
            folder: folder.to_path_buf(),
            path: cfg,
        });
    }
    let mut notes = Vec::new();
    let mut mats = Vec::new();
    let mut rads = Vec::new();
    for sub in ["scene", "aperture"] {
        let (m, r) = mat_and_rad(&model.join(sub))?;
        mats.extend(m.into_iter().map(|f| format!("model/{sub}/{f}")));
        rads.extend(r.into_iter().map(|f| format!("model/{sub}/{f}")));
    }
    let mut files = mats;
    files.extend(rads);

    let mut windows = Vec::new();
    let mut made = Vec::new();
    let states_path = model.join("aperture_group/states.json");
    if states_path.is_file() {
        let v = read_json(&states_path)?;
        let groups = v.as_object().ok_or_else(|| ImportError::Json {
            path: states_path.clone(),
            message: "not an object of aperture groups".into(),
        })?;
        for (group, states) in groups {
            let w = window_group(folder, &states_path, group, states)?;
            files.push(w.scene_file.clone());
            made.push((w.scene_file.clone(), w.scene_text.clone()));
            windows.push(w);
        }
    }
    for (sub, what) in [
        ("aperture_group/interior", "interior aperture groups"),
        ("scene_dynamic", "dynamic scene geometry"),
        ("ies", "IES luminaires"),
    ] {
        let d = model.join(sub);
        if d.is_dir()
            && std::fs::read_dir(&d)
                .map(|mut r| r.next().is_some())
                .unwrap_or(false)
        {
            notes.push(format!("model/{sub}: {what} are not imported"));
        }
    }

    let grids = listed(folder, "grid", "pts")?;
    let views = listed(folder, "view", "vf")?;

    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    let mut t = String::new();
    t.push_str(&format!(
        "# made by `daylight import honeybee` from a honeybee-radiance model folder\n\n\
         [site]\nweather = {}\n\n[scene]\nfiles = [\n",
        q(weather)
    ));
    for f in &files {
        t.push_str(&format!("  {},\n", q(f)));
    }
    t.push_str("]\n");
    for (name, file) in &grids {
        t.push_str(&format!(
            "\n[[sensors]]\nname = {}\nfile = {}\n",
            q(name),
            q(file)
        ));
    }
    for w in &windows {
        t.push_str(&format!(
            "\n[[windows]]\nname = {}\nmaterial = {}\nstates = [\n",
            q(&w.name),
            q(&w.material)
        ));
        for (s, b) in &w.states {
            t.push_str(&format!("  {{ name = {}, bsdf = {} }},\n", q(s), q(b)));
        }
        t.push_str("]\n");
    }
    for (name, file) in &views {
        t.push_str(&format!(
            "\n[[views]]\nname = {}\nfile = {}\n",
            q(name),
            q(file)
        ));
    }
    if windows.iter().any(|w| w.states.len() > 1) {
        // honeybee's first state is the group's default (open), the second
        // its shade: operated hour by hour as LM-83 prescribes, which needs
        // each group's direct sun
        t.push_str(
            "\n[output]\ndirect_sun = true\n\n[metrics]\nblinds = \"lm83\"   \
             # the aperture groups' first state open, the second closed\n",
        );
    }
    Ok(HoneybeeImport {
        config: t,
        notes,
        files: made,
    })
}

/// Imports `folder` and writes the configuration to `out`, which must lie
/// in `folder` itself (written to a temporary name, then renamed).
pub fn write_honeybee_config(
    folder: &Path,
    out: &Path,
    weather: &str,
) -> Result<HoneybeeImport, ImportError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ImportError::Io { path, source }
    };
    let f = std::fs::canonicalize(folder).map_err(io(folder))?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let o = std::fs::canonicalize(&parent).map_err(io(&parent))?;
    if o != f {
        return Err(ImportError::OutsideFolder {
            out: out.to_path_buf(),
            folder: folder.to_path_buf(),
        });
    }
    let import = import_honeybee(folder, weather)?;
    for (rel, text) in &import.files {
        let path = folder.join(rel);
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(io(d))?;
        }
        crate::files::write_atomic(&path, |w| {
            w.write_all(text.as_bytes())
                .map_err(|source| ImportError::Io {
                    path: path.clone(),
                    source,
                })
        })?;
    }
    crate::files::write_atomic(out, |w| {
        w.write_all(import.config.as_bytes())
            .map_err(|source| ImportError::Io {
                path: out.to_path_buf(),
                source,
            })
    })?;
    Ok(import)
}

/// One aperture group as a daylight window group.
struct Window {
    name: String,
    material: String,
    scene_file: String,
    scene_text: String,
    states: Vec<(String, String)>,
}

fn window_group(
    folder: &Path,
    states_path: &Path,
    group: &str,
    states: &serde_json::Value,
) -> Result<Window, ImportError> {
    let list = states.as_array().ok_or_else(|| ImportError::Json {
        path: states_path.to_path_buf(),
        message: format!("{group}: not a list of states"),
    })?;
    let dir = folder.join("model/aperture_group");
    let bsdf_dir = folder.join("model/bsdf");
    let mut out = Vec::new();
    let mut geometry: Option<(String, String)> = None;
    for (i, s) in list.iter().enumerate() {
        let key = format!("{group}[{i}]");
        let field = |k: &str| s.get(k).and_then(|v| v.as_str()).map(str::to_string);
        let id = field("identifier").ok_or_else(|| ImportError::Json {
            path: states_path.to_path_buf(),
            message: format!("{key}.identifier: missing"),
        })?;
        let default = field("default").ok_or_else(|| ImportError::Json {
            path: states_path.to_path_buf(),
            message: format!("{key}.default: missing"),
        })?;
        let rad = dir.join(&default);
        if !rad.is_file() {
            return Err(ImportError::MissingFile {
                file: states_path.to_path_buf(),
                key: format!("{key}.default"),
                name: default,
                missing: rad,
            });
        }
        let Some(tmtx) = field("tmtx") else {
            return Err(ImportError::StateWithoutBsdf {
                file: states_path.to_path_buf(),
                key,
            });
        };
        let xml = bsdf_dir.join(&tmtx);
        if !xml.is_file() {
            return Err(ImportError::MissingFile {
                file: states_path.to_path_buf(),
                key: format!("{key}.tmtx"),
                name: tmtx,
                missing: xml,
            });
        }
        if geometry.is_none() {
            let opts = daylight_scene::ParseOptions {
                data_files: false,
                ..Default::default()
            };
            let scene = daylight_scene::parse_files(&[&rad], &opts)?;
            let m = scene
                .primitives
                .iter()
                .find(|p| p.kind == "BSDF")
                .ok_or_else(|| ImportError::NoBsdfMaterial {
                    file: rad.clone(),
                    key: format!("{key}.default"),
                })?;
            let text = facing_in(&scene.primitives, &relative(folder, &rad), &key);
            geometry = Some((m.name.clone(), text));
        }
        out.push((id, relative(folder, &xml)));
    }
    let Some((material, scene_text)) = geometry else {
        return Err(ImportError::Json {
            path: states_path.to_path_buf(),
            message: format!("{group}: no states"),
        });
    };
    Ok(Window {
        name: group.to_string(),
        material,
        scene_file: format!("daylight/{group}.rad"),
        scene_text,
        states: out,
    })
}

/// The primitives of a state's geometry file as Radiance text, polygons
/// reversed: honeybee's apertures face out of the room (its `mtx.rad`
/// receivers are reversed for rfluxmtx), a daylight window group's BSDF
/// polygons face into it, as Radiance's BSDF material expects.
fn facing_in(prims: &[daylight_scene::Primitive], from: &str, key: &str) -> String {
    let mut t = format!(
        "# made by `daylight import honeybee` from {from} ({key}): its polygons\n\
         # reversed to face into the room, as a BSDF window's must\n"
    );
    for p in prims {
        let mut reals = p.reals.clone();
        if p.kind == "polygon" {
            let v: Vec<[f64; 3]> = p.vertices().collect();
            reals = v.iter().rev().flatten().copied().collect();
        }
        let join = |v: Vec<String>| v.join(" ");
        t.push_str(&format!(
            "\n{} {} {}\n{} {}\n{} {}\n{} {}\n",
            p.modifier,
            p.kind,
            p.name,
            p.strings.len(),
            join(p.strings.clone()),
            p.ints.len(),
            join(p.ints.iter().map(|i| i.to_string()).collect()),
            reals.len(),
            join(reals.iter().map(|r| format!("{r:?}")).collect()),
        ));
    }
    t
}

/// `path` (under `folder`) relative to `folder`, with `/` separators.
fn relative(folder: &Path, path: &Path) -> String {
    let r = path.strip_prefix(folder).unwrap_or(path);
    r.components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// The `.mat` and `.rad` file names of `dir` (none if it is absent),
/// sorted.
fn mat_and_rad(dir: &Path) -> Result<(Vec<String>, Vec<String>), ImportError> {
    if !dir.is_dir() {
        return Ok((Vec::new(), Vec::new()));
    }
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|source| ImportError::Io {
        path: dir.to_path_buf(),
        source,
    })? {
        let e = e.map_err(|source| ImportError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        if e.path().is_file() {
            names.push(e.file_name().to_string_lossy().into_owned());
        }
    }
    names.sort();
    let pick = |ext: &str| {
        names
            .iter()
            .filter(|n| n.ends_with(ext))
            .cloned()
            .collect::<Vec<_>>()
    };
    Ok((pick(".mat"), pick(".rad")))
}

fn read_json(path: &Path) -> Result<serde_json::Value, ImportError> {
    let text = std::fs::read_to_string(path).map_err(|source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| ImportError::Json {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// The grids or views `model/<sub>/_info.json` lists (none without it), as
/// (identifier, relative file), each file checked.
fn listed(folder: &Path, sub: &str, ext: &str) -> Result<Vec<(String, String)>, ImportError> {
    let info = folder.join("model").join(sub).join("_info.json");
    if !info.is_file() {
        return Ok(Vec::new());
    }
    let v = read_json(&info)?;
    let list = v.as_array().ok_or_else(|| ImportError::Json {
        path: info.clone(),
        message: "not a list".into(),
    })?;
    let mut out = Vec::new();
    for (i, g) in list.iter().enumerate() {
        let id = g
            .get("full_id")
            .or_else(|| g.get("identifier"))
            .and_then(|x| x.as_str())
            .ok_or_else(|| ImportError::Json {
                path: info.clone(),
                message: format!("[{i}].full_id: missing"),
            })?;
        let file = folder.join("model").join(sub).join(format!("{id}.{ext}"));
        if !file.is_file() {
            return Err(ImportError::MissingFile {
                file: info.clone(),
                key: format!("[{i}].full_id"),
                name: id.to_string(),
                missing: file,
            });
        }
        out.push((id.to_string(), relative(folder, &file)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    //! The folder is written here as honeybee-radiance 1.66.299's
    //! `model_to_rad_folder` writes it (the file names, states.json,
    //! `_info.json` and the quoted `./model/bsdf/...` BSDF path are copied
    //! from its output for a room with two aperture groups); the BSDF is
    //! the office's blinds30.xml.
    use super::*;
    use crate::project::Project;

    fn repo() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn write(path: &Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    fn state_rad(group: &str, k: usize, x0: f64, x1: f64) -> String {
        let poly = format!(
            "polygon win_{k}\n0\n0\n12 {x0} 0.0 0.8 {x1} 0.0 0.8 {x1} 0.0 2.4 {x0} 0.0 2.4"
        );
        format!(
            "# STATE 1 for \"{group}\"\n\nvoid BSDF blinds_{k}\n6 0.0 \"./model/bsdf/blinds30.xml\" \
             0.01 0.01 1.0 .\n0\n0\n\nblinds_{k} {poly}"
        )
    }

    /// A honeybee model folder: a 6 x 8 x 3 m room, two aperture groups
    /// each with a clear and a blinds state (both given a BSDF), one grid.
    fn model_folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("daylight-hb-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let m = d.join("model");
        write(
            &m.join("folder.cfg"),
            "[GLOBAL]\nstatic_apertures = __static_apertures__\n",
        );
        write(
            &m.join("scene/envelope.mat"),
            "void plastic generic_wall_0.50\n0\n0\n5 0.5 0.5 0.5 0.0 0.0\n\n\
             void plastic generic_floor_0.20\n0\n0\n5 0.2 0.2 0.2 0.0 0.0\n",
        );
        let box_faces = [
            ("generic_floor_0.20", "Bottom", "0 0 0 0 8 0 6 8 0 6 0 0"),
            ("generic_wall_0.50", "Top", "0 0 3 6 0 3 6 8 3 0 8 3"),
            ("generic_wall_0.50", "Front", "6 8 0 0 8 0 0 8 3 6 8 3"),
            ("generic_wall_0.50", "Left", "0 8 0 0 0 0 0 0 3 0 8 3"),
            ("generic_wall_0.50", "Right", "6 0 0 6 8 0 6 8 3 6 0 3"),
            ("generic_wall_0.50", "Back", "0 0 0 0.5 0 0 0.5 0 3 0 0 3"),
        ];
        let mut env = String::new();
        for (m, n, v) in box_faces {
            env.push_str(&format!("{m} polygon office_{n}\n0\n0\n12 {v}\n\n"));
        }
        write(&m.join("scene/envelope.rad"), &env);
        write(&m.join("scene/envelope.blk"), "# black copies: not read\n");
        std::fs::create_dir_all(m.join("bsdf")).unwrap();
        std::fs::copy(
            repo().join("scenes/office/blinds30.xml"),
            m.join("bsdf/blinds30.xml"),
        )
        .unwrap();
        let mut states = Vec::new();
        for (k, (x0, x1)) in [(0.5, 2.7), (3.3, 5.5)].into_iter().enumerate() {
            let g = format!("group_{k}");
            for s in 0..2 {
                write(
                    &m.join(format!("aperture_group/{g}..default..{s}.rad")),
                    &state_rad(&g, k, x0, x1),
                );
            }
            states.push(format!(
                "\"{g}\": [{{\"identifier\": \"0_{g}\", \"default\": \"./{g}..default..0.rad\", \
                 \"tmtx\": \"blinds30.xml\"}}, {{\"identifier\": \"1_{g}\", \"default\": \
                 \"./{g}..default..1.rad\", \"tmtx\": \"blinds30.xml\"}}]"
            ));
        }
        write(
            &m.join("aperture_group/states.json"),
            &format!("{{{}}}", states.join(", ")),
        );
        let mut pts = String::new();
        for i in 0..6 {
            for j in 0..8 {
                pts.push_str(&format!("{}.5 {}.5 0.8 0.0 0.0 1.0\n", i, j));
            }
        }
        write(&m.join("grid/office_grid.pts"), &pts);
        write(
            &m.join("grid/_info.json"),
            "[{\"count\": 48, \"name\": \"office\", \"identifier\": \"office_grid\", \
             \"group\": \"\", \"full_id\": \"office_grid\"}]",
        );
        write(
            &m.join("view/inside.vf"),
            "rvu -vtv -vp 3.0 6.0 1.2 -vd 0.0 -1.0 0.0 -vu 0.0 0.0 1.0 -vh 60.0 -vv 60.0",
        );
        write(
            &m.join("view/_info.json"),
            "[{\"name\": \"inside\", \"identifier\": \"inside\", \"group\": \"\", \"full_id\": \"inside\"}]",
        );
        d
    }

    fn weather() -> String {
        repo()
            .join("scenes/weather/oakland.epw")
            .canonicalize()
            .unwrap()
            .display()
            .to_string()
    }

    #[test]
    fn a_model_folder_becomes_a_project_that_plans() {
        let d = model_folder("ok");
        let out = d.join("daylight.toml");
        write_honeybee_config(&d, &out, &weather()).unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        let c: crate::project::config::Config = toml::from_str(&text).unwrap();
        assert_eq!(
            c.scene.files,
            [
                "model/scene/envelope.mat",
                "model/scene/envelope.rad",
                "daylight/group_0.rad",
                "daylight/group_1.rad",
            ]
        );
        assert_eq!(c.sensors.len(), 1);
        assert_eq!(c.sensors[0].name.as_deref(), Some("office_grid"));
        assert_eq!(
            c.sensors[0].file.as_deref(),
            Some("model/grid/office_grid.pts")
        );
        assert_eq!(c.windows.len(), 2);
        assert_eq!(c.windows[1].name, "group_1");
        assert_eq!(c.windows[1].material, "blinds_1");
        let s: Vec<_> = c.windows[0]
            .states
            .iter()
            .map(|s| (s.name.as_str(), s.bsdf.as_str()))
            .collect();
        assert_eq!(
            s,
            [
                ("0_group_0", "model/bsdf/blinds30.xml"),
                ("1_group_0", "model/bsdf/blinds30.xml")
            ]
        );
        assert_eq!(c.views.len(), 1);
        assert_eq!(c.views[0].file, "model/view/inside.vf");
        // the group's polygons, reversed to face into the room (+y)
        let g = daylight_scene::parse_files(
            &[d.join("daylight/group_0.rad")],
            &daylight_scene::ParseOptions {
                search: daylight_scene::SearchPath::new(vec![], Some(d.clone())),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            g.primitives[0].data_file,
            Some(d.join("./model/bsdf/blinds30.xml"))
        );
        let v: Vec<[f64; 3]> = g.primitives[1].vertices().collect();
        let (a, b, c3) = (v[0], v[1], v[2]);
        let (u, w) = ([b[0] - a[0], b[2] - a[2]], [c3[0] - a[0], c3[2] - a[2]]);
        // normal's y component of (b - a) x (c - a), all points at y = 0
        assert!(u[1] * w[0] - u[0] * w[1] > 0.0, "{v:?}");
        assert_eq!(v[0], [0.5, 0.0, 2.4]);
        assert!(c.output.direct_sun);
        let m = c.metrics.as_ref().expect("[metrics]");
        assert_eq!(m.blinds, crate::project::config::BlindsMode::Lm83);
        // The plan reads the scene: the BSDF named "./model/bsdf/..." from
        // model/aperture_group/ is found at the project root.
        let plan = Project::from_config(&out).unwrap().plan();
        assert!(plan.is_ok(), "{}", plan.err().unwrap());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn missing_files_are_named_with_their_key() {
        let d1 = model_folder("missing");
        let w = weather();
        std::fs::remove_file(d1.join("model/aperture_group/group_1..default..1.rad")).unwrap();
        let e = import_honeybee(&d1, &w).unwrap_err().to_string();
        assert!(
            e.contains("states.json: group_1[1].default names \"./group_1..default..1.rad\""),
            "{e}"
        );

        let d = model_folder("bsdf");
        std::fs::remove_file(d.join("model/bsdf/blinds30.xml")).unwrap();
        let e = import_honeybee(&d, &w).unwrap_err().to_string();
        assert!(e.contains("group_0[0].tmtx names \"blinds30.xml\""), "{e}");
        assert!(e.contains("model/bsdf/blinds30.xml does not exist"), "{e}");

        let d2 = model_folder("grid");
        std::fs::remove_file(d2.join("model/grid/office_grid.pts")).unwrap();
        let e = import_honeybee(&d2, &w).unwrap_err().to_string();
        assert!(
            e.contains("grid/_info.json: [0].full_id names \"office_grid\""),
            "{e}"
        );

        let d3 = model_folder("glass");
        write(
            &d3.join("model/aperture_group/states.json"),
            "{\"group_0\": [{\"identifier\": \"0_group_0\", \"default\": \"./group_0..default..0.rad\"}]}",
        );
        let e = import_honeybee(&d3, &w).unwrap_err().to_string();
        assert!(e.contains("states.json: group_0[0] has no tmtx"), "{e}");

        let e = import_honeybee(&d3.join("model"), &w)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a honeybee-radiance model folder"), "{e}");
        let e = write_honeybee_config(&d, &std::env::temp_dir().join("x.toml"), &w)
            .unwrap_err()
            .to_string();
        assert!(e.contains("must be written into the model folder"), "{e}");
        for f in [d1, d, d2, d3] {
            let _ = std::fs::remove_dir_all(&f);
        }
    }
}
