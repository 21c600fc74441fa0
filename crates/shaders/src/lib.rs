//! The WGSL sources of daylight, compiled into the binary, and the one
//! loader that assembles a shader from its files.
//!
//! Every shader lives in the top-level `shaders/` folder and is embedded
//! here once, by file name ([`files`]). WGSL has no includes: a file that
//! uses another file's functions, structs, constants or bindings says so
//! in header lines at its top, before its first line that is not a `//`
//! comment:
//!
//! ```text
//! // requires: bvh_traverse.wgsl bsdf_packed.wgsl
//! // requires: trace_layout.wgsl
//! ```
//!
//! [`load`] returns the file preceded by everything it requires,
//! transitively: each file once, dependencies first (depth first, in the
//! order listed), joined by newlines. A cycle or an unknown file is a
//! [`ShaderError`] naming the files. The result ([`Shader`]) is labelled by
//! the file's name, which wgpu uses as the module and pipeline label.
//!
//! Every crate that compiles or validates a shader gets its source here:
//! `daylight-gpu` (the product and glare kernels), `daylight-trace` (the
//! path tracer), `daylight-accel` (BVH traversal) and `daylight-bsdf` (the
//! BSDF evaluation kernel), and so do the tests that validate every file
//! with naga. With the `layout` feature, the `layout` module reads a
//! shader's struct layouts and constants through naga's front end, for the
//! tests that compare them with their Rust twins.

use std::ops::Range;
use std::sync::OnceLock;

#[cfg(feature = "layout")]
pub mod layout;

/// The embedded files: name under `shaders/` and text.
const FILES: &[(&str, &str)] = &[
    (
        "bsdf_eval.wgsl",
        include_str!("../../../shaders/bsdf_eval.wgsl"),
    ),
    (
        "bsdf_packed.wgsl",
        include_str!("../../../shaders/bsdf_packed.wgsl"),
    ),
    (
        "bvh_traverse.wgsl",
        include_str!("../../../shaders/bvh_traverse.wgsl"),
    ),
    (
        "glare_reduce.wgsl",
        include_str!("../../../shaders/glare_reduce.wgsl"),
    ),
    ("matmul.wgsl", include_str!("../../../shaders/matmul.wgsl")),
    ("pcg.wgsl", include_str!("../../../shaders/pcg.wgsl")),
    (
        "shirley_chiu.wgsl",
        include_str!("../../../shaders/shirley_chiu.wgsl"),
    ),
    (
        "trace_layout.wgsl",
        include_str!("../../../shaders/trace_layout.wgsl"),
    ),
    (
        "trace_paths.wgsl",
        include_str!("../../../shaders/trace_paths.wgsl"),
    ),
    (
        "trace_receivers.wgsl",
        include_str!("../../../shaders/trace_receivers.wgsl"),
    ),
    (
        "trace_sampling.wgsl",
        include_str!("../../../shaders/trace_sampling.wgsl"),
    ),
    (
        "trace_sun.wgsl",
        include_str!("../../../shaders/trace_sun.wgsl"),
    ),
];

/// The prefix of a header line naming required files.
pub const REQUIRES: &str = "// requires:";

/// Why a shader could not be assembled.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShaderError {
    /// A file that is not there (not embedded, or not found by the lookup).
    #[error("no WGSL file {file:?}{}", required_by.as_ref().map(|r| format!(" (required by {r})")).unwrap_or_default())]
    Unknown {
        /// The missing file.
        file: String,
        /// The file whose header names it; none for the file asked for.
        required_by: Option<String>,
    },
    /// Files that require each other: `chain[0]` requires `chain[1]` and
    /// so on, and the last is the first again.
    #[error("cyclic `// requires:` headers: {}", chain.join(" -> "))]
    Cycle {
        /// The files of the cycle, the first repeated at the end.
        chain: Vec<String>,
    },
}

/// One file's place in an assembled [`Shader`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Part {
    /// The file name.
    pub file: String,
    /// Its bytes in [`Shader::source`].
    pub range: Range<usize>,
}

/// An assembled WGSL module: one file and everything it requires.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Shader {
    label: String,
    source: String,
    parts: Vec<Part>,
}

impl Shader {
    /// The file asked for: the module's label.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The WGSL text: the required files, then the file itself.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The files in the order they were joined, the labelled one last.
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// The file and 1-based line of byte `offset` of [`Shader::source`]
    /// (to read a compiler's message about the joined text).
    pub fn locate(&self, offset: usize) -> Option<(&str, usize)> {
        let p = self.parts.iter().find(|p| p.range.contains(&offset))?;
        let line = self.source[p.range.start..offset].matches('\n').count() + 1;
        Some((&p.file, line))
    }
}

/// The names of the embedded files, sorted.
pub fn files() -> impl Iterator<Item = &'static str> {
    FILES.iter().map(|&(name, _)| name)
}

/// The text of one embedded file as it is, without what it requires.
pub fn raw(file: &str) -> Option<&'static str> {
    FILES
        .iter()
        .find(|&&(n, _)| n == file)
        .map(|&(_, text)| text)
}

/// The files named by the `// requires:` lines of `text`'s header (the
/// lines before its first line that is not a `//` comment), in order.
pub fn requires(text: &str) -> Vec<&str> {
    text.lines()
        .take_while(|l| l.trim_start().starts_with("//"))
        .filter_map(|l| l.trim_start().strip_prefix(REQUIRES))
        .flat_map(str::split_whitespace)
        .collect()
}

/// The embedded file `file` with everything it requires ([`assemble`] over
/// the embedded files). Each file is assembled once per process.
///
/// ```
/// let s = daylight_shaders::load("bsdf_eval.wgsl").unwrap();
/// assert_eq!(s.label(), "bsdf_eval.wgsl");
/// let files: Vec<&str> = s.parts().iter().map(|p| p.file.as_str()).collect();
/// assert_eq!(files, ["shirley_chiu.wgsl", "pcg.wgsl", "bsdf_packed.wgsl", "bsdf_eval.wgsl"]);
/// ```
pub fn load(file: &str) -> Result<&'static Shader, ShaderError> {
    static ALL: OnceLock<Vec<Result<Shader, ShaderError>>> = OnceLock::new();
    let all = ALL.get_or_init(|| files().map(|f| assemble(f, raw)).collect());
    match files().position(|f| f == file) {
        Some(i) => all[i].as_ref().map_err(Clone::clone),
        None => Err(ShaderError::Unknown {
            file: file.into(),
            required_by: None,
        }),
    }
}

/// `file` with everything it requires, transitively, the texts found by
/// `lookup` (file name to text, `None` if there is no such file): each file
/// once, the dependencies of a file before it, in the order its header
/// lists them, joined by newlines.
pub fn assemble<'a>(
    file: &str,
    mut lookup: impl FnMut(&str) -> Option<&'a str>,
) -> Result<Shader, ShaderError> {
    let mut order = Vec::new();
    visit(file, None, &mut lookup, &mut Vec::new(), &mut order)?;
    let mut source = String::new();
    let mut parts = Vec::with_capacity(order.len());
    for (i, (name, text)) in order.into_iter().enumerate() {
        if i > 0 {
            source.push('\n');
        }
        let start = source.len();
        source.push_str(text);
        parts.push(Part {
            file: name,
            range: start..source.len(),
        });
    }
    Ok(Shader {
        label: file.into(),
        source,
        parts,
    })
}

/// Depth-first post-order over the requirements; `stack` holds the files
/// being visited (a file met again there closes a cycle), `order` the
/// files done.
fn visit<'a>(
    file: &str,
    required_by: Option<&str>,
    lookup: &mut impl FnMut(&str) -> Option<&'a str>,
    stack: &mut Vec<String>,
    order: &mut Vec<(String, &'a str)>,
) -> Result<(), ShaderError> {
    if order.iter().any(|(n, _)| n == file) {
        return Ok(());
    }
    if let Some(at) = stack.iter().position(|n| n == file) {
        let mut chain = stack[at..].to_vec();
        chain.push(file.into());
        return Err(ShaderError::Cycle { chain });
    }
    let text = lookup(file).ok_or_else(|| ShaderError::Unknown {
        file: file.into(),
        required_by: required_by.map(Into::into),
    })?;
    stack.push(file.into());
    for dep in requires(text) {
        visit(dep, Some(file), lookup, stack, order)?;
    }
    stack.pop();
    order.push((file.into(), text));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set<'a>(files: &'a [(&'a str, &'a str)]) -> impl FnMut(&str) -> Option<&'a str> + 'a {
        move |f| files.iter().find(|(n, _)| *n == f).map(|(_, t)| *t)
    }

    fn order(s: &Shader) -> Vec<&str> {
        s.parts.iter().map(|p| p.file.as_str()).collect()
    }

    #[test]
    fn header_lines_name_the_requirements() {
        let text = "// requires: a.wgsl b.wgsl\n//\n// text\n  // requires: c.wgsl\n\n// requires: late.wgsl\nfn f() {}\n";
        assert_eq!(requires(text), ["a.wgsl", "b.wgsl", "c.wgsl"]);
        assert!(requires("fn f() {}\n// requires: a.wgsl\n").is_empty());
        assert!(requires("").is_empty());
    }

    #[test]
    fn dependencies_come_first_each_once() {
        let files = [
            ("top", "// requires: left right\ntop"),
            ("left", "// requires: base\nleft"),
            ("right", "// requires: base left\nright"),
            ("base", "base"),
        ];
        let s = assemble("top", set(&files)).unwrap();
        assert_eq!(order(&s), ["base", "left", "right", "top"]);
        assert_eq!(s.label(), "top");
        assert_eq!(
            s.source(),
            "base\n// requires: base\nleft\n// requires: base left\nright\n// requires: left right\ntop"
        );
        for p in s.parts() {
            let (_, text) = files.iter().find(|(n, _)| *n == p.file).unwrap();
            assert_eq!(&s.source()[p.range.clone()], *text);
        }
        assert_eq!(s.locate(0), Some(("base", 1)));
        assert_eq!(s.locate(s.source().len() - 1), Some(("top", 2)));
        assert_eq!(s.locate(s.source().len()), None);
    }

    #[test]
    fn cycles_and_unknown_files_are_errors() {
        let files = [
            ("a", "// requires: b\n"),
            ("b", "// requires: c\n"),
            ("c", "// requires: a\n"),
            ("self", "// requires: self\n"),
            ("broken", "// requires: base missing\n"),
            ("base", ""),
        ];
        let e = assemble("a", set(&files)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cyclic `// requires:` headers: a -> b -> c -> a"
        );
        let e = assemble("self", set(&files)).unwrap_err();
        assert_eq!(e.to_string(), "cyclic `// requires:` headers: self -> self");
        let e = assemble("broken", set(&files)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "no WGSL file \"missing\" (required by broken)"
        );
        let e = assemble("nothing", set(&files)).unwrap_err();
        assert_eq!(e.to_string(), "no WGSL file \"nothing\"");
        assert!(load("nothing.wgsl").is_err());
    }

    #[test]
    fn every_embedded_file_is_in_the_folder_and_loads() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
        let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".wgsl"))
            .collect();
        on_disk.sort();
        let embedded: Vec<&str> = files().collect();
        assert_eq!(
            on_disk, embedded,
            "FILES lists every file of shaders/, sorted"
        );
        for f in files() {
            let s = load(f).unwrap();
            assert_eq!(s.label(), f);
            assert_eq!(s.parts().last().unwrap().file, f);
            let text = std::fs::read_to_string(dir.join(f)).unwrap();
            assert_eq!(raw(f), Some(text.as_str()));
        }
    }

    #[test]
    fn the_tracer_is_assembled_as_before() {
        // The order the hand-written concatenations had, now from headers.
        let s = load("trace_paths.wgsl").unwrap();
        assert_eq!(
            order(s),
            [
                "bvh_traverse.wgsl",
                "shirley_chiu.wgsl",
                "pcg.wgsl",
                "bsdf_packed.wgsl",
                "trace_layout.wgsl",
                "trace_sampling.wgsl",
                "trace_receivers.wgsl",
                "trace_paths.wgsl",
            ]
        );
        let s = load("trace_sun.wgsl").unwrap();
        assert_eq!(
            order(s),
            [
                "bvh_traverse.wgsl",
                "trace_layout.wgsl",
                "pcg.wgsl",
                "trace_sampling.wgsl",
                "trace_sun.wgsl",
            ]
        );
    }
}
