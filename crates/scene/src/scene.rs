//! Loading Radiance scene and material files into plain records.
//!
//! Loading runs in two stages, as pbrt-v4 parses before it builds:
//!
//! 1. Read: each file is split into primitives and `!commands`. `!xform`,
//!    `!genbox` and `!cat` are run natively (never through a shell), with
//!    files resolved relative to the folder of the file that names them, and
//!    pipelines such as `!genbox m b 1 1 1 | xform -t 2 0 0` applied stage by
//!    stage. A file that is already being read is an include loop.
//! 2. Resolve: every primitive's type and argument counts are checked, its
//!    reals must be finite, polygons must be non-degenerate and planar, and
//!    each modifier name is bound to the most recent earlier definition (as
//!    oconv does, across the files in the order given).
//!
//! Nothing is built: the result is a list of [`Primitive`] records, each
//! with the file and line it came from.

use crate::error::{ErrorKind, Location, Result, SceneError, Warning};
use crate::reader::{split_command, Item, Reader};
use crate::search::SearchPath;
use crate::transform::{apply, expand_arrays, parse_run, XformRun};
use crate::types::{check_counts, check_reflectances, type_info, Category};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One primitive as written: `modifier type name`, then string, integer
/// and real arguments. For `alias`, `strings` holds the one target name.
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    /// The modifier name (`void` for none).
    pub modifier: String,
    /// The type word (`polygon`, `plastic`, ...).
    pub kind: String,
    /// The identifier.
    pub name: String,
    /// String arguments.
    pub strings: Vec<String>,
    /// Integer arguments.
    pub ints: Vec<i64>,
    /// Real arguments.
    pub reals: Vec<f64>,
    /// Where it was written (for generated primitives: the `!command` line).
    pub location: Location,
    /// Index in [`Scene::primitives`] of the modifier, `None` for `void`
    /// (filled by the resolve stage).
    pub modifier_ref: Option<usize>,
    /// The data file a `BSDF` or `aBSDF` material names (its XML), found
    /// by [`ParseOptions::search`]; `None` for other types, or with
    /// [`ParseOptions::no_file_access`].
    pub data_file: Option<PathBuf>,
}

impl Primitive {
    /// The category of this primitive's type, if Radiance knows the type.
    pub fn category(&self) -> Option<Category> {
        type_info(&self.kind).map(|t| t.category)
    }

    /// Vertices of a polygon (groups of three reals).
    pub fn vertices(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.reals.chunks_exact(3).map(|c| [c[0], c[1], c[2]])
    }
}

/// The default [`ParseOptions::max_primitives`]: 20 million primitives, some
/// 8 GB of records (about 400 bytes each for a quadrilateral) before any
/// triangle is built: more than any daylight model needs, and within the
/// memory of a workstation.
pub const DEFAULT_MAX_PRIMITIVES: usize = 20_000_000;

/// The default [`ParseOptions::max_include_depth`]: files including files
/// 64 deep.
pub const DEFAULT_MAX_INCLUDE_DEPTH: usize = 64;

/// The default [`ParseOptions::max_file_reads`]: one million files opened
/// by `!xform` and `!cat` (a stadium of a hundred thousand chairs, each
/// `!xform`ed from one file, opens it a hundred thousand times).
pub const DEFAULT_MAX_FILE_READS: usize = 1_000_000;

/// Options for loading.
#[derive(Clone, Debug)]
pub struct ParseOptions {
    /// Demote unsupported types and commands from errors to warnings (the
    /// primitives are kept as records; unsupported commands are skipped).
    pub allow_unsupported: bool,
    /// Refuse to open any file named by a `!command` (for untrusted
    /// input, such as the fuzzer's): such commands become errors.
    pub no_file_access: bool,
    /// The most primitives loading may make, counted as includes and
    /// copies expand (before the copies are made): a file, a `!command`
    /// or the files together passing it is an error
    /// ([`ErrorKind::PrimitiveBudget`]) at the line that passed it, and
    /// loading stops there. Default [`DEFAULT_MAX_PRIMITIVES`].
    pub max_primitives: usize,
    /// The deepest nesting of files including files (the files given are
    /// depth 1): deeper is an error ([`ErrorKind::IncludeDepth`]) at the
    /// including line. Default [`DEFAULT_MAX_INCLUDE_DEPTH`].
    pub max_include_depth: usize,
    /// The most files `!xform` and `!cat` may open in all (a file opened
    /// by two `!xform` lines counts twice): more is an error
    /// ([`ErrorKind::TooManyFileReads`]) at the line that passed it, and
    /// loading stops there. It bounds the time of includes that fan out
    /// (31 files each `!xform`ing the next twice open 2^31 files, however
    /// few primitives they hold). Default [`DEFAULT_MAX_FILE_READS`].
    pub max_file_reads: usize,
    /// Where files named inside scene files (a BSDF's XML, `!xform`,
    /// `!cat` and `genprism` files) are looked for; the default looks in
    /// the naming file's folder alone.
    pub search: SearchPath,
    /// Look up the data files of `BSDF` and `aBSDF` materials while
    /// loading, a file found nowhere being an error at the material's line
    /// (default). Off, as oconv (which never opens them), a material's
    /// [`Primitive::data_file`] stays `None`.
    pub data_files: bool,
}

impl Default for ParseOptions {
    fn default() -> Self {
        ParseOptions {
            allow_unsupported: false,
            no_file_access: false,
            max_primitives: DEFAULT_MAX_PRIMITIVES,
            max_include_depth: DEFAULT_MAX_INCLUDE_DEPTH,
            max_file_reads: DEFAULT_MAX_FILE_READS,
            search: SearchPath::default(),
            data_files: true,
        }
    }
}

/// A loaded scene: records in file order, with the warnings found.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Every primitive, in the order oconv would see them.
    pub primitives: Vec<Primitive>,
    /// Problems that did not stop loading.
    pub warnings: Vec<Arc<Warning>>,
    /// Every file read, in order.
    pub files: Vec<PathBuf>,
}

impl Scene {
    /// The material that ends the modifier chain of primitive `i`: aliases
    /// are followed, patterns and textures skipped; mixtures end the chain.
    /// `None` for a `void` chain.
    pub fn material_of(&self, i: usize) -> Option<usize> {
        let mut cur = self.primitives[i].modifier_ref;
        let mut steps = 0;
        while let Some(m) = cur {
            let p = &self.primitives[m];
            match p.category() {
                Some(Category::Material) | Some(Category::Mixture) => return Some(m),
                Some(Category::Alias) => {
                    cur = self.alias_target(m).or(p.modifier_ref);
                }
                _ => cur = p.modifier_ref,
            }
            steps += 1;
            if steps > self.primitives.len() {
                return None;
            }
        }
        None
    }

    /// The primitive an alias stands for (bound at load time).
    pub fn alias_target(&self, i: usize) -> Option<usize> {
        let p = &self.primitives[i];
        let target = p.strings.first()?;
        (0..i).rev().find(|&j| {
            &self.primitives[j].name == target
                && self.primitives[j]
                    .category()
                    .is_some_and(|c| c.is_modifier())
        })
    }

    /// The vertices of the polygon named `name` (the last one of that
    /// name, as later definitions win in Radiance), or an error naming it.
    pub fn polygon(&self, name: &str) -> Result<Vec<[f64; 3]>> {
        self.primitives
            .iter()
            .rev()
            .find(|p| p.name == name && p.kind == "polygon")
            .map(|p| p.vertices().collect())
            .ok_or_else(|| SceneError::new(ErrorKind::NoSuchPolygon(name.to_string())))
    }

    /// Counts of primitives by type word, sorted by type.
    pub fn counts(&self) -> Vec<(String, usize)> {
        let mut m: HashMap<&str, usize> = HashMap::new();
        for p in &self.primitives {
            *m.entry(p.kind.as_str()).or_default() += 1;
        }
        let mut v: Vec<(String, usize)> = m.into_iter().map(|(k, n)| (k.to_string(), n)).collect();
        v.sort();
        v
    }
}

/// The outcome of checking files: the scene (records that passed) and
/// every error found.
#[derive(Debug, Default)]
pub struct Checked {
    /// The records that passed, resolved.
    pub scene: Scene,
    /// Every error, in file order.
    pub errors: Vec<SceneError>,
}

impl Checked {
    /// One line for people: `N primitives from F files: E errors, W warnings`.
    pub fn summary(&self) -> String {
        format!(
            "{} primitives from {} files: {} errors, {} warnings",
            self.scene.primitives.len(),
            self.scene.files.len(),
            self.errors.len(),
            self.scene.warnings.len()
        )
    }

    /// Every diagnostic as a compiler prints it, warnings first, then
    /// errors: `room.rad:12: warning: ...`, `room.rad:14: error: ...`
    /// (`error: ...` without a location).
    pub fn diagnostics(&self) -> Vec<String> {
        let warnings = self.scene.warnings.iter().map(|w| w.to_string());
        let errors = self.errors.iter().map(|e| match &e.location {
            Some(l) => format!("{l}: error: {}", e.kind),
            None => format!("error: {}", e.kind),
        });
        warnings.chain(errors).collect()
    }
}

/// Loads scene files in order (as `oconv a.rad b.mat c.rad`) and returns
/// the scene, or the first error. Loading is bounded by the options'
/// primitive budget, include depth and file reads.
pub fn parse_files<P: AsRef<Path>>(paths: &[P], opts: &ParseOptions) -> Result<Scene> {
    let mut c = check_files(paths, opts);
    if c.errors.is_empty() {
        Ok(c.scene)
    } else {
        Err(c.errors.swap_remove(0))
    }
}

/// Parses scene text as if it were the file `name` (includes resolve
/// relative to `name`'s folder).
pub fn parse_str(text: &str, name: &Path, opts: &ParseOptions) -> Result<Scene> {
    let mut loader = Loader::new(opts);
    let prims = loader.read_text(text, name);
    let mut c = finish(loader, prims);
    if c.errors.is_empty() {
        Ok(c.scene)
    } else {
        Err(c.errors.swap_remove(0))
    }
}

/// Loads scene files and collects every error instead of stopping at the
/// first (a syntax error still ends the file it is in).
pub fn check_files<P: AsRef<Path>>(paths: &[P], opts: &ParseOptions) -> Checked {
    let mut loader = Loader::new(opts);
    let mut prims = Vec::new();
    for p in paths {
        // what the files before hold counts against the budget too
        loader.base = prims.len();
        prims.extend(loader.read_file(p.as_ref(), None));
        if loader.halted {
            break;
        }
    }
    finish(loader, prims)
}

fn finish(loader: Loader<'_>, prims: Vec<Primitive>) -> Checked {
    let Loader {
        opts,
        warnings,
        mut errors,
        files,
        ..
    } = loader;
    let mut warnings = warnings;
    let primitives = resolve(prims, opts, &mut warnings, &mut errors);
    Checked {
        scene: Scene {
            primitives,
            warnings: warnings.into_iter().map(Arc::new).collect(),
            files,
        },
        errors,
    }
}

struct Loader<'o> {
    opts: &'o ParseOptions,
    stack: Vec<PathBuf>,
    warnings: Vec<Warning>,
    errors: Vec<SceneError>,
    files: Vec<PathBuf>,
    /// Files opened by commands so far.
    file_reads: usize,
    /// Primitives of the files given before the one being read.
    base: usize,
    /// A bound was passed: nothing more is read.
    halted: bool,
}

impl<'o> Loader<'o> {
    fn new(opts: &'o ParseOptions) -> Self {
        Loader {
            opts,
            stack: Vec::new(),
            warnings: Vec::new(),
            errors: Vec::new(),
            files: Vec::new(),
            file_reads: 0,
            base: 0,
            halted: false,
        }
    }

    /// Whether `have + more` primitives, with those of the files given
    /// before, stay within the budget; if not, records the error at `at`
    /// (the line that would pass it) and halts. Every list being built
    /// ends up whole in the scene, so this is checked at every level of
    /// includes, before copies are made.
    fn within_budget(&mut self, have: usize, more: usize, at: &Location) -> bool {
        let total = self.base.saturating_add(have).saturating_add(more);
        if total <= self.opts.max_primitives {
            return true;
        }
        if !self.halted {
            self.errors.push(SceneError::at(
                at.clone(),
                ErrorKind::PrimitiveBudget {
                    limit: self.opts.max_primitives,
                    total,
                },
            ));
        }
        self.halted = true;
        false
    }

    /// Reads one file; errors go to `self.errors` (so that a bad include
    /// does not hide the rest of the scene).
    fn read_file(&mut self, path: &Path, from: Option<&Location>) -> Vec<Primitive> {
        if self.halted {
            return Vec::new();
        }
        if let Some(at) = from {
            if self.stack.len() >= self.opts.max_include_depth {
                self.errors.push(SceneError::at(
                    at.clone(),
                    ErrorKind::IncludeDepth {
                        limit: self.opts.max_include_depth,
                        path: path.to_path_buf(),
                    },
                ));
                return Vec::new();
            }
            self.file_reads += 1;
            if self.file_reads > self.opts.max_file_reads {
                self.errors.push(SceneError::at(
                    at.clone(),
                    ErrorKind::TooManyFileReads {
                        limit: self.opts.max_file_reads,
                        path: path.to_path_buf(),
                    },
                ));
                self.halted = true;
                return Vec::new();
            }
        }
        if self.opts.no_file_access && from.is_some() {
            self.errors.push(SceneError {
                location: from.cloned(),
                kind: ErrorKind::BadCommand {
                    command: "include".into(),
                    message: format!("file access is off: {}", path.display()),
                },
            });
            return Vec::new();
        }
        let key = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if self.stack.contains(&key) {
            let e = SceneError {
                location: from.cloned(),
                kind: ErrorKind::IncludeLoop(path.to_path_buf()),
            };
            self.errors.push(e);
            return Vec::new();
        }
        let text = match std::fs::read(path) {
            Ok(b) => String::from_utf8_lossy(&b).into_owned(),
            Err(source) => {
                self.errors.push(SceneError {
                    location: from.cloned(),
                    kind: ErrorKind::Io {
                        path: path.to_path_buf(),
                        source,
                    },
                });
                return Vec::new();
            }
        };
        self.files.push(path.to_path_buf());
        self.stack.push(key);
        let out = self.read_text(&text, path);
        self.stack.pop();
        out
    }

    fn read_text(&mut self, text: &str, path: &Path) -> Vec<Primitive> {
        let file: Arc<Path> = Arc::from(path);
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut r = Reader::new(text, file);
        let mut out = Vec::new();
        loop {
            if self.halted {
                break;
            }
            match r.next_item() {
                Item::Eof => break,
                Item::Command(cmd, line) => {
                    let loc = r.loc_at(line);
                    match self.command(&cmd, &loc, &dir) {
                        Ok(p) => {
                            if self.within_budget(out.len(), p.len(), &loc) {
                                out.extend(p);
                            }
                        }
                        Err(e) => self.report(e),
                    }
                }
                Item::Primitive => match read_primitive(&mut r) {
                    Ok(mut p) => {
                        self.locate_data_file(&mut p, &dir);
                        let at = p.location.clone();
                        if self.within_budget(out.len(), 1, &at) {
                            out.push(p);
                        }
                    }
                    Err(e) => {
                        // The rest of the file cannot be framed reliably.
                        self.errors.push(e);
                        break;
                    }
                },
            }
        }
        out
    }

    /// The file `name` named by `what` from a file in folder `dir`, found
    /// by the search path (with file access off: `dir`/`name`, which the
    /// reader then refuses).
    fn locate(&self, what: &str, name: &str, dir: &Path, loc: &Location) -> Result<PathBuf> {
        if self.opts.no_file_access {
            return Ok(dir.join(name));
        }
        self.opts.search.find(name, dir).map_err(|tried| {
            SceneError::at(
                loc.clone(),
                ErrorKind::FileNotFound {
                    what: what.to_string(),
                    name: name.to_string(),
                    tried,
                },
            )
        })
    }

    /// Finds the XML of a `BSDF` (string 1, after the thickness) or
    /// `aBSDF` (string 0) material; a file found nowhere is an error at
    /// the material's line.
    fn locate_data_file(&mut self, p: &mut Primitive, dir: &Path) {
        let index = match p.kind.as_str() {
            "BSDF" => 1,
            "aBSDF" => 0,
            _ => return,
        };
        if self.opts.no_file_access || !self.opts.data_files {
            return;
        }
        let Some(name) = p.strings.get(index) else {
            return; // the resolve stage reports the counts
        };
        let what = format!("{} {:?}", p.kind, p.name);
        match self.locate(&what, name, dir, &p.location) {
            Ok(f) => p.data_file = Some(f),
            Err(e) => self.errors.push(e),
        }
    }

    /// Records an error, or a warning when unsupported things are allowed.
    fn report(&mut self, e: SceneError) {
        let demote = self.opts.allow_unsupported
            && matches!(
                e.kind,
                ErrorKind::UnsupportedCommand(_) | ErrorKind::Unsupported { .. }
            );
        match (demote, e.location) {
            (true, Some(location)) => self.warnings.push(Warning {
                location,
                kind: e.kind,
            }),
            (_, location) => self.errors.push(SceneError {
                location,
                kind: e.kind,
            }),
        }
    }

    fn command(&mut self, cmd: &str, loc: &Location, dir: &Path) -> Result<Vec<Primitive>> {
        let bad = |command: &str, message: String| {
            SceneError::at(
                loc.clone(),
                ErrorKind::BadCommand {
                    command: command.to_string(),
                    message,
                },
            )
        };
        let stages = split_command(cmd).map_err(|m| bad("command", m))?;
        let mut prims: Option<Vec<Primitive>> = None;
        for stage in &stages {
            let prog = Path::new(&stage[0])
                .file_name()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string();
            let args = &stage[1..];
            prims = Some(match prog.as_str() {
                "xform" => self.xform(args, prims.take(), loc, dir)?,
                "genbox" if prims.is_none() => {
                    let proto = prototype(loc);
                    crate::genbox::genbox(args, &proto).map_err(|m| bad("genbox", m))?
                }
                "genprism" if prims.is_none() => {
                    let proto = prototype(loc);
                    let no_files = self.opts.no_file_access;
                    let search = &self.opts.search;
                    let mut read = |f: &str| -> std::result::Result<String, String> {
                        if no_files {
                            return Err("file access is off".into());
                        }
                        let path = search.find(f, dir).map_err(|tried| {
                            let t: Vec<String> =
                                tried.iter().map(|p| p.display().to_string()).collect();
                            format!("{f:?} not found; tried {}", t.join(", "))
                        })?;
                        std::fs::read_to_string(&path)
                            .map_err(|e| format!("cannot read {}: {e}", path.display()))
                    };
                    crate::genprism::genprism(args, &proto, &mut read)
                        .map_err(|m| bad("genprism", m))?
                }
                "cat" if prims.is_none() => {
                    if args.is_empty() {
                        return Err(bad("cat", "no file named".into()));
                    }
                    let mut v = Vec::new();
                    for f in args {
                        let path = self.locate("cat", f, dir, loc)?;
                        let more = self.read_file(&path, Some(loc));
                        if !self.within_budget(v.len(), more.len(), loc) {
                            return Ok(Vec::new());
                        }
                        v.extend(more);
                    }
                    v
                }
                _ => {
                    return Err(SceneError::at(
                        loc.clone(),
                        ErrorKind::UnsupportedCommand(stage[0].clone()),
                    ))
                }
            });
        }
        Ok(prims.unwrap_or_default())
    }

    fn xform(
        &mut self,
        args: &[String],
        input: Option<Vec<Primitive>>,
        loc: &Location,
        dir: &Path,
    ) -> Result<Vec<Primitive>> {
        let bad = |message: String| {
            SceneError::at(
                loc.clone(),
                ErrorKind::BadCommand {
                    command: "xform".into(),
                    message,
                },
            )
        };
        let runs: Vec<XformRun> = expand_arrays(args)
            .map_err(bad)?
            .iter()
            .map(|a| parse_run(a))
            .collect::<std::result::Result<_, _>>()
            .map_err(bad)?;
        let mut out = Vec::new();
        // Each file is read once and transformed per copy.
        let mut cache: HashMap<String, Vec<Primitive>> = HashMap::new();
        for run in &runs {
            let sources: Vec<Vec<Primitive>> = if run.files.is_empty() {
                match &input {
                    Some(p) => vec![p.clone()],
                    None => return Err(bad("no input file (standard input is not read)".into())),
                }
            } else {
                let mut v = Vec::new();
                for f in &run.files {
                    if !cache.contains_key(f) {
                        let path = self.locate("xform", f, dir, loc)?;
                        let p = self.read_file(&path, Some(loc));
                        cache.insert(f.clone(), p);
                    }
                    v.push(cache[f].clone());
                }
                v
            };
            for src in sources {
                // counted before the copy is made
                if !self.within_budget(out.len(), src.len(), loc) {
                    return Ok(Vec::new());
                }
                for mut p in src {
                    apply(run, &mut p);
                    out.push(p);
                }
            }
            if self.halted {
                return Ok(Vec::new());
            }
        }
        Ok(out)
    }
}

fn prototype(loc: &Location) -> Primitive {
    Primitive {
        modifier: String::new(),
        kind: String::new(),
        name: String::new(),
        strings: Vec::new(),
        ints: Vec::new(),
        reals: Vec::new(),
        location: loc.clone(),
        modifier_ref: None,
        data_file: None,
    }
}

fn read_primitive(r: &mut Reader<'_>) -> Result<Primitive> {
    let (modifier, line) = r.expect_word("a modifier")?;
    let location = r.loc_at(line);
    let (kind, _) = r.expect_word("a primitive type")?;
    let (name, _) = r.expect_word("an identifier")?;
    let mut p = prototype(&location);
    p.modifier = modifier;
    p.kind = kind;
    p.name = name;
    if p.kind == "alias" {
        let (target, _) = r.expect_word("the aliased modifier")?;
        p.strings.push(target);
        return Ok(p);
    }
    let ns = r.expect_count("the string argument count")?;
    for _ in 0..ns {
        p.strings.push(r.expect_word("a string argument")?.0);
    }
    let ni = r.expect_count("the integer argument count")?;
    for _ in 0..ni {
        let (w, l) = r.expect_word("an integer argument")?;
        p.ints.push(w.parse().map_err(|_| {
            SceneError::at(
                r.loc_at(l),
                ErrorKind::NotANumber {
                    expected: "an integer",
                    found: w.clone(),
                },
            )
        })?);
    }
    let nr = r.expect_count("the real argument count")?;
    for i in 0..nr {
        let (w, l) = r.expect_word("a real argument")?;
        let v: f64 = w.parse().map_err(|_| {
            SceneError::at(
                r.loc_at(l),
                ErrorKind::NotANumber {
                    expected: "a real number",
                    found: w.clone(),
                },
            )
        })?;
        if !v.is_finite() {
            return Err(SceneError::at(
                r.loc_at(l),
                ErrorKind::NotFinite {
                    what: p.kind.clone(),
                    name: p.name.clone(),
                    index: i,
                    value: w,
                },
            ));
        }
        p.reals.push(v);
    }
    Ok(p)
}

/// Relative tolerance for polygon planarity (fraction of the polygon's
/// size), and the area below which a polygon counts as degenerate.
const PLANAR_TOL: f64 = 1e-4;

fn polygon_check(p: &Primitive) -> Option<ErrorKind> {
    let v: Vec<[f64; 3]> = p.vertices().collect();
    // Newell's normal.
    let mut n = [0.0f64; 3];
    for i in 0..v.len() {
        let a = v[i];
        let b = v[(i + 1) % v.len()];
        n[0] += (a[1] - b[1]) * (a[2] + b[2]);
        n[1] += (a[2] - b[2]) * (a[0] + b[0]);
        n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let mut size: f64 = 0.0;
    for a in &v {
        for b in &v {
            let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
            size = size.max(d);
        }
    }
    let size = size.sqrt();
    if len <= 1e-12 * size.max(1e-300) * size || size == 0.0 {
        return Some(ErrorKind::DegeneratePolygon(p.name.clone()));
    }
    let nn = [n[0] / len, n[1] / len, n[2] / len];
    let c: [f64; 3] = [0, 1, 2].map(|k| v.iter().map(|x| x[k]).sum::<f64>() / v.len() as f64);
    let off = v
        .iter()
        .map(|x| ((x[0] - c[0]) * nn[0] + (x[1] - c[1]) * nn[1] + (x[2] - c[2]) * nn[2]).abs())
        .fold(0.0, f64::max);
    if off > PLANAR_TOL * size {
        return Some(ErrorKind::NonPlanarPolygon {
            name: p.name.clone(),
            offset: off,
        });
    }
    None
}

fn resolve(
    prims: Vec<Primitive>,
    opts: &ParseOptions,
    warnings: &mut Vec<Warning>,
    errors: &mut Vec<SceneError>,
) -> Vec<Primitive> {
    let mut out: Vec<Primitive> = Vec::with_capacity(prims.len());
    // Most recent definition of each modifier name.
    let mut mods: HashMap<String, usize> = HashMap::new();
    let mut surfaces: HashMap<String, ()> = HashMap::new();
    for mut p in prims {
        let loc = p.location.clone();
        let err = |kind| SceneError::at(loc.clone(), kind);
        let Some(info) = type_info(&p.kind) else {
            errors.push(err(ErrorKind::UnknownType(p.kind.clone())));
            continue;
        };
        if !info.supported {
            let kind = ErrorKind::Unsupported {
                category: info.category.name(),
                kind: p.kind.clone(),
                name: p.name.clone(),
            };
            if opts.allow_unsupported {
                warnings.push(Warning {
                    location: loc.clone(),
                    kind,
                });
            } else {
                errors.push(err(kind));
                continue;
            }
        } else if let Err(message) =
            check_counts(&p.kind, p.strings.len(), p.ints.len(), p.reals.len())
        {
            errors.push(err(ErrorKind::BadArguments {
                what: p.kind.clone(),
                name: p.name.clone(),
                message,
            }));
            continue;
        } else {
            let bad = |message| ErrorKind::BadArguments {
                what: p.kind.clone(),
                name: p.name.clone(),
                message,
            };
            match check_reflectances(&p.kind, &p.reals) {
                Err(message) => {
                    errors.push(err(bad(message)));
                    continue;
                }
                Ok(Some(message)) => warnings.push(Warning {
                    location: loc.clone(),
                    kind: bad(message),
                }),
                Ok(None) => {}
            }
        }
        if p.modifier != "void" {
            match mods.get(&p.modifier) {
                Some(&m) => p.modifier_ref = Some(m),
                None => {
                    let kind = if surfaces.contains_key(&p.modifier) {
                        ErrorKind::NotAModifier {
                            modifier: p.modifier.clone(),
                            name: p.name.clone(),
                        }
                    } else {
                        ErrorKind::UndefinedModifier {
                            modifier: p.modifier.clone(),
                            name: p.name.clone(),
                        }
                    };
                    errors.push(err(kind));
                    continue;
                }
            }
        }
        if info.category == Category::Alias && !mods.contains_key(&p.strings[0]) {
            errors.push(err(ErrorKind::UndefinedAlias {
                name: p.name.clone(),
                target: p.strings[0].clone(),
            }));
            continue;
        }
        if p.kind == "antimatter" {
            if let Some(m) = p
                .strings
                .iter()
                .find(|s| *s != "void" && !mods.contains_key(*s) && *s != &p.name)
            {
                errors.push(err(ErrorKind::UndefinedModifier {
                    modifier: m.clone(),
                    name: p.name.clone(),
                }));
                continue;
            }
        }
        if p.kind == "polygon" {
            match polygon_check(&p) {
                Some(k @ ErrorKind::DegeneratePolygon(_))
                | Some(k @ ErrorKind::NonPlanarPolygon { .. }) => warnings.push(Warning {
                    location: loc.clone(),
                    kind: k,
                }),
                _ => {}
            }
        }
        let idx = out.len();
        if info.category.is_modifier() {
            mods.insert(p.name.clone(), idx);
        } else {
            surfaces.insert(p.name.clone(), ());
        }
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder under the system's temporary folder.
    fn folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("daylight-scene-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// `f0.rad` holds `base`; each `fK.rad` `!xform`s `f(K-1).rad` twice,
    /// so `fK.rad` expands to `2^K` copies of `base`.
    fn doubling(dir: &Path, levels: usize, base: &str) -> PathBuf {
        std::fs::write(dir.join("f0.rad"), base).unwrap();
        for k in 1..=levels {
            std::fs::write(
                dir.join(format!("f{k}.rad")),
                format!(
                    "!xform -t 1 0 0 f{j}.rad\n!xform -t 0 1 0 f{j}.rad\n",
                    j = k - 1
                ),
            )
            .unwrap();
        }
        dir.join(format!("f{levels}.rad"))
    }

    const POLYGON: &str = "void polygon p\n0\n0\n9 0 0 0 1 0 0 0 1 0\n";

    #[test]
    fn include_fan_out_is_stopped_by_the_primitive_budget() {
        let dir = folder("budget");
        // 2^30 polygons: memory used to grow until the process was killed
        let top = doubling(&dir, 30, POLYGON);
        let opts = ParseOptions {
            max_primitives: 1000,
            ..ParseOptions::default()
        };
        let e = parse_files(&[&top], &opts).unwrap_err();
        // f10.rad is the first to pass 1000 (512 + 512), at its second line
        assert!(
            matches!(
                e.kind,
                ErrorKind::PrimitiveBudget {
                    limit: 1000,
                    total: 1024
                }
            ),
            "{e}"
        );
        let at = e.location.as_ref().unwrap();
        assert_eq!(
            (at.file.file_name().unwrap(), at.line),
            ("f10.rad".as_ref(), 2)
        );
        assert!(e.to_string().contains("f10.rad:2:"), "{e}");
        // exactly the budget is allowed
        let opts = ParseOptions {
            max_primitives: 1024,
            ..ParseOptions::default()
        };
        let s = parse_files(&[dir.join("f10.rad")], &opts).unwrap();
        assert_eq!(s.primitives.len(), 1024);
        // the files given together count against the budget too
        let opts = ParseOptions {
            max_primitives: 1500,
            ..ParseOptions::default()
        };
        let e = parse_files(&[dir.join("f10.rad"), dir.join("f9.rad")], &opts).unwrap_err();
        assert!(
            matches!(e.kind, ErrorKind::PrimitiveBudget { total: 1536, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("f9.rad:2:"), "{e}");
        // the default budget is in force without asking
        assert_eq!(
            ParseOptions::default().max_primitives,
            DEFAULT_MAX_PRIMITIVES
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn include_fan_out_of_empty_files_is_stopped_by_the_file_reads() {
        let dir = folder("reads");
        // no primitive at all, but 2^31 files to open
        let top = doubling(&dir, 30, "# nothing\n");
        let opts = ParseOptions {
            max_file_reads: 5000,
            ..ParseOptions::default()
        };
        let e = parse_files(&[&top], &opts).unwrap_err();
        assert!(
            matches!(e.kind, ErrorKind::TooManyFileReads { limit: 5000, .. }),
            "{e}"
        );
        assert!(e.location.is_some(), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn include_depth_is_bounded() {
        let dir = folder("depth");
        std::fs::write(dir.join("d0.rad"), POLYGON).unwrap();
        for k in 1..=80 {
            std::fs::write(
                dir.join(format!("d{k}.rad")),
                format!("!xform d{}.rad\n", k - 1),
            )
            .unwrap();
        }
        let e = parse_files(&[dir.join("d80.rad")], &ParseOptions::default()).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ErrorKind::IncludeDepth {
                    limit: DEFAULT_MAX_INCLUDE_DEPTH,
                    ..
                }
            ),
            "{e}"
        );
        // d80 is depth 1: d17 (depth 64) names the file one level too deep
        assert!(e.to_string().contains("d17.rad:1:"), "{e}");
        let s = parse_files(&[dir.join("d60.rad")], &ParseOptions::default()).unwrap();
        assert_eq!(s.primitives.len(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
