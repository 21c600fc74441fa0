//! Where a file named inside a scene file is looked for, as Radiance looks.
//!
//! Radiance's `getpath` finds a relative file name (a BSDF's XML, an
//! included scene) in the directories of the `RAYPATH` environment variable,
//! whose usual first entry is `.`, the current directory; projects (and
//! honeybee-radiance's model folders) therefore name files relative to the
//! project root, whatever folder the naming scene file lives in. A
//! [`SearchPath`] holds that list explicitly (the caller reads `RAYPATH`
//! once, at its entry point, and passes it down) and tries, in order:
//!
//! 1. an absolute name as it is;
//! 2. each `RAYPATH` directory (a relative one relative to the current
//!    directory below, as `.` in `RAYPATH` means the current directory);
//! 3. the current directory ([`SearchPath::current`]: for a project, the
//!    folder of its configuration file);
//! 4. the folder of the scene file that names it.
//!
//! The default (no `RAYPATH`, no current directory) tries the naming file's
//! folder alone.

use std::path::{Path, PathBuf};

/// The directories a file named inside a scene file is looked for in.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SearchPath {
    /// The `RAYPATH` directories, in order (see [`SearchPath::parse_raypath`]).
    pub raypath: Vec<PathBuf>,
    /// The current directory: for a project, its configuration file's
    /// folder; `None` to skip this step.
    pub current: Option<PathBuf>,
}

impl SearchPath {
    /// A search path of `raypath` directories and the `current` directory.
    pub fn new(raypath: Vec<PathBuf>, current: Option<PathBuf>) -> Self {
        SearchPath { raypath, current }
    }

    /// The directories of a `RAYPATH` value: split on the platform's path
    /// separator (`:` on Unix, `;` on Windows), empty entries dropped.
    pub fn parse_raypath(value: &str) -> Vec<PathBuf> {
        std::env::split_paths(value)
            .filter(|p| !p.as_os_str().is_empty())
            .collect()
    }

    /// The candidate paths for `name`, named from a file in folder `dir`,
    /// in the order they are tried (an absolute `name` is its one
    /// candidate).
    pub fn candidates(&self, name: &str, dir: &Path) -> Vec<PathBuf> {
        let n = Path::new(name);
        if n.is_absolute() {
            return vec![n.to_path_buf()];
        }
        let mut out: Vec<PathBuf> = Vec::new();
        let mut push = |d: PathBuf| {
            // `.` entries are dropped, so that `.` in RAYPATH and the
            // current directory are one candidate
            let c: PathBuf = d
                .join(n)
                .components()
                .filter(|k| !matches!(k, std::path::Component::CurDir))
                .collect();
            if !out.contains(&c) {
                out.push(c);
            }
        };
        for d in &self.raypath {
            match (&self.current, d.is_absolute()) {
                (Some(cur), false) => push(cur.join(d)),
                _ => push(d.clone()),
            }
        }
        if let Some(cur) = &self.current {
            push(cur.clone());
        }
        push(dir.to_path_buf());
        out
    }

    /// The first candidate for `name` (named from a file in folder `dir`)
    /// that is a file; the list of every candidate tried if none is.
    pub fn find(&self, name: &str, dir: &Path) -> Result<PathBuf, Vec<PathBuf>> {
        let c = self.candidates(name, dir);
        match c.iter().find(|p| p.is_file()) {
            Some(p) => Ok(p.clone()),
            None => Err(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_raypath_current_then_own_folder() {
        let s = SearchPath::new(
            vec![PathBuf::from("/lib/ray"), PathBuf::from(".")],
            Some(PathBuf::from("/proj")),
        );
        let c = s.candidates("bsdf/x.xml", Path::new("/proj/scene"));
        assert_eq!(
            c,
            vec![
                PathBuf::from("/lib/ray/bsdf/x.xml"),
                // "." is the current directory, tried once
                PathBuf::from("/proj/bsdf/x.xml"),
                PathBuf::from("/proj/scene/bsdf/x.xml"),
            ]
        );
        assert_eq!(
            s.candidates("/abs/x.xml", Path::new("/proj/scene")),
            vec![PathBuf::from("/abs/x.xml")]
        );
        assert_eq!(
            SearchPath::default().candidates("x.xml", Path::new("a")),
            vec![PathBuf::from("a/x.xml")]
        );
    }

    #[test]
    fn raypath_splits_on_the_separator() {
        let v = std::env::join_paths(["/a", "", "b"]).unwrap();
        assert_eq!(
            SearchPath::parse_raypath(v.to_str().unwrap()),
            vec![PathBuf::from("/a"), PathBuf::from("b")]
        );
    }
}
