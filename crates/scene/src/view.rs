//! Views as rpict and vwrays read them (`-vt? -vp -vd -vu -vh -vv -vo -va
//! -vs -vl`, `-vf file`), and the ray through each image point.
//!
//! The ray formulas are those of Radiance's `setview`/`viewray` (image.c):
//! image coordinates run 0..1 left to right and bottom to top; a fisheye's
//! corner pixels that fall outside its circle have no ray. Views are
//! checked as `setview` checks them, with its messages.

use crate::error::{ErrorKind, Result, SceneError};
use std::path::Path;

/// Radiance's `FTINY`, used as `view.c` uses it: on angles (degrees) and on
/// the aft clipping distance, where below it means "no aft plane" (an
/// absolute length there, as in Radiance; the only one in view setup).
const FTINY: f64 = 1e-6;

/// The projection of a view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewType {
    /// `-vtv`: perspective.
    Perspective,
    /// `-vtl`: parallel.
    Parallel,
    /// `-vtc`: cylindrical panorama.
    Cylindrical,
    /// `-vth`: hemispherical fisheye.
    Hemispherical,
    /// `-vta`: angular fisheye.
    Angular,
    /// `-vts`: planisphere (stereographic) fisheye.
    Planisphere,
}

impl ViewType {
    /// The view type for its letter (`v`, `l`, `c`, `h`, `a`, `s`).
    pub fn from_letter(c: char) -> Option<ViewType> {
        Some(match c {
            'v' => ViewType::Perspective,
            'l' => ViewType::Parallel,
            'c' => ViewType::Cylindrical,
            'h' => ViewType::Hemispherical,
            'a' => ViewType::Angular,
            's' => ViewType::Planisphere,
            _ => return None,
        })
    }

    /// The letter Radiance uses for this type.
    pub fn letter(self) -> char {
        match self {
            ViewType::Perspective => 'v',
            ViewType::Parallel => 'l',
            ViewType::Cylindrical => 'c',
            ViewType::Hemispherical => 'h',
            ViewType::Angular => 'a',
            ViewType::Planisphere => 's',
        }
    }
}

/// View parameters as written (Radiance's `VIEW` before `setview`).
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Projection.
    pub kind: ViewType,
    /// `-vp`: view point.
    pub vp: [f64; 3],
    /// `-vd`: view direction.
    pub vdir: [f64; 3],
    /// `-vu`: up vector.
    pub vup: [f64; 3],
    /// `-vh`: horizontal size (degrees, or world units for parallel).
    pub horiz: f64,
    /// `-vv`: vertical size.
    pub vert: f64,
    /// `-vo`: fore clipping distance.
    pub vfore: f64,
    /// `-va`: aft clipping distance (0: none).
    pub vaft: f64,
    /// `-vs`: horizontal shift, in image widths.
    pub hoff: f64,
    /// `-vl`: vertical lift, in image heights.
    pub voff: f64,
    /// The last view file line that set options, for errors found when
    /// the whole view is checked.
    last_line: Option<crate::Location>,
}

impl Default for View {
    /// Radiance's `STDVIEW`.
    fn default() -> Self {
        View {
            kind: ViewType::Perspective,
            vp: [0.0, 0.0, 0.0],
            vdir: [0.0, 1.0, 0.0],
            vup: [0.0, 0.0, 1.0],
            horiz: 45.0,
            vert: 45.0,
            vfore: 0.0,
            vaft: 0.0,
            hoff: 0.0,
            voff: 0.0,
            last_line: None,
        }
    }
}

fn bad(msg: impl Into<String>) -> SceneError {
    SceneError::new(ErrorKind::BadView(msg.into()))
}

impl View {
    /// Applies view options from `args` (words as on a command line). A
    /// `-vf file` reads that view file (relative to `dir`) in place.
    /// Other words are an error.
    pub fn apply_args(&mut self, args: &[String], dir: &Path) -> Result<()> {
        let mut i = 0;
        while i < args.len() {
            let n = self.apply_one(&args[i..], dir)?;
            i += n;
        }
        Ok(())
    }

    /// Applies one option at the start of `args`; returns how many words it
    /// used.
    fn apply_one(&mut self, args: &[String], dir: &Path) -> Result<usize> {
        let a = args[0].as_str();
        let f = |k: usize| -> Result<f64> {
            let w = args
                .get(k)
                .ok_or_else(|| bad(format!("option {a} needs more values")))?;
            w.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("option {a}: not a number: \"{w}\"")))
        };
        let v3 = || -> Result<[f64; 3]> { Ok([f(1)?, f(2)?, f(3)?]) };
        match a {
            "-vp" => self.vp = v3()?,
            "-vd" => self.vdir = v3()?,
            "-vu" => self.vup = v3()?,
            "-vh" => self.horiz = f(1)?,
            "-vv" => self.vert = f(1)?,
            "-vo" => self.vfore = f(1)?,
            "-va" => self.vaft = f(1)?,
            "-vs" => self.hoff = f(1)?,
            "-vl" => self.voff = f(1)?,
            "-vf" => {
                let file = args.get(1).ok_or_else(|| bad("option -vf needs a file"))?;
                let path = dir.join(file);
                let text = std::fs::read_to_string(&path).map_err(|source| {
                    SceneError::new(ErrorKind::Io {
                        path: path.clone(),
                        source,
                    })
                })?;
                self.apply_file_text(&text, &path)?;
                return Ok(2);
            }
            t if t.len() == 4 && t.starts_with("-vt") => {
                let c = t.chars().nth(3).unwrap_or(' ');
                self.kind = ViewType::from_letter(c)
                    .ok_or_else(|| bad(format!("unknown view type \"{c}\"")))?;
                return Ok(1);
            }
            _ => return Err(bad(format!("unknown view option \"{a}\""))),
        }
        Ok(match a {
            "-vp" | "-vd" | "-vu" => 4,
            _ => 2,
        })
    }

    /// Applies the views in a view file's text, as Radiance's `viewfile`:
    /// each line whose first word names a view program (`rview`, `rpict`,
    /// `rvu`, `rpiece`, `pinterp`, `vwrays`, or `VIEW=`) contributes its
    /// `-v` options; other words on such a line are skipped, as `sscanview`
    /// skips them. Lines that start directly with `-v` are taken too.
    pub fn apply_file_text(&mut self, text: &str, path: &Path) -> Result<()> {
        let dir = path.parent().unwrap_or(Path::new(""));
        let mut found = false;
        let mut last = 0;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            let (first, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
            let prog = Path::new(first)
                .file_name()
                .and_then(|s| s.to_str())
                .unwrap_or("");
            let words: Vec<String> = if first.starts_with("-v") {
                line.split_whitespace().map(String::from).collect()
            } else if first.starts_with("VIEW=") {
                let r = &line[5..];
                r.split_whitespace().map(String::from).collect()
            } else if ["rview", "rpict", "rvu", "rpiece", "pinterp", "vwrays"]
                .iter()
                .any(|p| prog.starts_with(p))
            {
                rest.split_whitespace().map(String::from).collect()
            } else {
                continue;
            };
            let mut i = 0;
            while i < words.len() {
                if words[i].starts_with("-v") {
                    let used = self.apply_one(&words[i..], dir).map_err(|e| SceneError {
                        location: Some(crate::Location::new(path, n + 1)),
                        kind: e.kind,
                    })?;
                    i += used;
                    found = true;
                    last = n + 1;
                } else {
                    i += 1;
                }
            }
        }
        if !found {
            return Err(SceneError::new(ErrorKind::BadView(format!(
                "{}: no view in file",
                path.display()
            ))));
        }
        self.last_line = Some(crate::Location::new(path, last));
        Ok(())
    }

    /// Reads a view file (`.vf`).
    pub fn from_file(path: &Path) -> Result<View> {
        let text = std::fs::read_to_string(path).map_err(|source| {
            SceneError::new(ErrorKind::Io {
                path: path.to_path_buf(),
                source,
            })
        })?;
        let mut v = View::default();
        v.apply_file_text(&text, path)?;
        v.checked()
    }

    /// This view if [`View::setup`] accepts it; else its error, located at
    /// the last view file line that set options (a view file's `-vd 0 0
    /// 0` names the file and line).
    fn checked(mut self) -> Result<View> {
        let at = self.last_line.take();
        match self.setup() {
            Ok(_) => Ok(self),
            Err(mut e) => {
                if e.location.is_none() {
                    e.location = at;
                }
                Err(e)
            }
        }
    }

    /// A view file's view (or the default view without one), then view
    /// options applied over it (as `vwrays -vf FILE OPTIONS`).
    pub fn from_file_and_args(file: Option<&Path>, args: Option<&str>) -> Result<View> {
        // The options may complete the file's view, so it is checked as a
        // whole, after both.
        let mut v = View::default();
        if let Some(f) = file {
            let text = std::fs::read_to_string(f).map_err(|source| {
                SceneError::new(ErrorKind::Io {
                    path: f.to_path_buf(),
                    source,
                })
            })?;
            v.apply_file_text(&text, f)?;
        }
        if let Some(o) = args {
            let words: Vec<String> = o.split_whitespace().map(String::from).collect();
            v.apply_args(&words, Path::new(""))?;
        }
        v.checked()
    }

    /// Parses view options such as `-vta -vp 1 2 3 -vh 180 -vv 180`.
    pub fn from_args(args: &str) -> Result<View> {
        let mut v = View::default();
        let words: Vec<String> = args.split_whitespace().map(String::from).collect();
        v.apply_args(&words, Path::new(""))?;
        Ok(v)
    }

    /// Checks the view and computes its image vectors (Radiance's
    /// `setview`).
    pub fn setup(&self) -> Result<ViewSetup> {
        let v = self;
        if v.vaft < -FTINY || (v.vaft > FTINY && v.vaft <= v.vfore) {
            return Err(bad("illegal fore/aft clipping plane"));
        }
        let [x, y, z] = v.vdir;
        let vdir = normalize(v.vdir)
            .ok_or_else(|| bad(format!("zero view direction (-vd {x} {y} {z})")))?;
        let [x, y, z] = v.vup;
        let vup = normalize(v.vup)
            .ok_or_else(|| bad(format!("zero view up vector (-vu {x} {y} {z})")))?;
        let mut hvec =
            normalize(cross(vdir, vup)).ok_or_else(|| bad("view up parallel to view direction"))?;
        let mut vvec = cross(hvec, vdir);
        const IH: &str = "illegal horizontal view size";
        const IV: &str = "illegal vertical view size";
        if v.horiz <= FTINY {
            return Err(bad(IH));
        }
        if v.vert <= FTINY {
            return Err(bad(IV));
        }
        let d2r = std::f64::consts::PI / 180.0;
        let (hn2, vn2) = match v.kind {
            ViewType::Parallel => (v.horiz, v.vert),
            ViewType::Perspective => {
                if v.horiz >= 180.0 - FTINY {
                    return Err(bad(IH));
                }
                if v.vert >= 180.0 - FTINY {
                    return Err(bad(IV));
                }
                (
                    2.0 * (v.horiz * d2r / 2.0).tan(),
                    2.0 * (v.vert * d2r / 2.0).tan(),
                )
            }
            ViewType::Cylindrical => {
                if v.horiz > 360.0 + FTINY {
                    return Err(bad(IH));
                }
                if v.vert >= 180.0 - FTINY {
                    return Err(bad(IV));
                }
                (v.horiz * d2r, 2.0 * (v.vert * d2r / 2.0).tan())
            }
            ViewType::Angular => {
                if v.horiz > 360.0 + FTINY {
                    return Err(bad(IH));
                }
                if v.vert > 360.0 + FTINY {
                    return Err(bad(IV));
                }
                (v.horiz * d2r, v.vert * d2r)
            }
            ViewType::Hemispherical => {
                if v.horiz > 180.0 + FTINY {
                    return Err(bad(IH));
                }
                if v.vert > 180.0 + FTINY {
                    return Err(bad(IV));
                }
                (
                    2.0 * (v.horiz * d2r / 2.0).sin(),
                    2.0 * (v.vert * d2r / 2.0).sin(),
                )
            }
            ViewType::Planisphere => {
                if v.horiz >= 360.0 - FTINY {
                    return Err(bad(IH));
                }
                if v.vert >= 360.0 - FTINY {
                    return Err(bad(IV));
                }
                let f = |a: f64| 2.0 * (a * d2r / 2.0).sin() / (1.0 + (a * d2r / 2.0).cos());
                (f(v.horiz), f(v.vert))
            }
        };
        if !matches!(v.kind, ViewType::Angular | ViewType::Planisphere) {
            if v.kind != ViewType::Cylindrical {
                hvec = scale(hvec, hn2);
            }
            vvec = scale(vvec, vn2);
        }
        Ok(ViewSetup {
            view: v.clone(),
            vdir,
            hvec,
            vvec,
            hn2: hn2 * hn2,
            vn2: vn2 * vn2,
        })
    }
}

/// A checked view with its image vectors, ready to make rays.
#[derive(Clone, Debug)]
pub struct ViewSetup {
    /// The view as given.
    pub view: View,
    /// Unit view direction.
    pub vdir: [f64; 3],
    /// Horizontal image vector (scaled as Radiance scales it).
    pub hvec: [f64; 3],
    /// Vertical image vector.
    pub vvec: [f64; 3],
    /// Squared horizontal image extent.
    pub hn2: f64,
    /// Squared vertical image extent.
    pub vn2: f64,
}

/// A ray from a view: origin, unit direction, and the aft clipping length
/// (0: unlimited).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewRay {
    /// Origin.
    pub origin: [f64; 3],
    /// Unit direction.
    pub dir: [f64; 3],
    /// Maximum distance (0: none).
    pub max_dist: f64,
}

impl ViewSetup {
    /// The view's aspect ratio (height over width), Radiance's `viewaspect`.
    pub fn aspect(&self) -> f64 {
        (self.vn2 / self.hn2).sqrt()
    }

    /// The ray through image point (x, y), both in 0..1 from the bottom
    /// left; `None` outside a fisheye's circle (Radiance's `viewray`).
    pub fn ray(&self, x: f64, y: f64) -> Option<ViewRay> {
        let v = &self.view;
        let x = x + v.hoff - 0.5;
        let y = y + v.voff - 0.5;
        let comb = |z: f64, x: f64, y: f64| -> [f64; 3] {
            [0, 1, 2].map(|k| z * self.vdir[k] + x * self.hvec[k] + y * self.vvec[k])
        };
        let from = |d: [f64; 3]| -> [f64; 3] { [0, 1, 2].map(|k| v.vp[k] + v.vfore * d[k]) };
        let aft = if v.vaft > FTINY {
            v.vaft - v.vfore
        } else {
            0.0
        };
        match v.kind {
            ViewType::Parallel => {
                let o = [0, 1, 2].map(|k| {
                    v.vp[k] + v.vfore * self.vdir[k] + x * self.hvec[k] + y * self.vvec[k]
                });
                Some(ViewRay {
                    origin: o,
                    dir: self.vdir,
                    max_dist: aft,
                })
            }
            ViewType::Perspective | ViewType::Cylindrical => {
                let d = if v.kind == ViewType::Perspective {
                    comb(1.0, x, y)
                } else {
                    let a = x * v.horiz * (std::f64::consts::PI / 180.0);
                    comb(a.cos(), a.sin(), y)
                };
                let o = from(d);
                let len = length(d);
                Some(ViewRay {
                    origin: o,
                    dir: scale(d, 1.0 / len),
                    max_dist: aft * len,
                })
            }
            ViewType::Hemispherical => {
                let z = 1.0 - x * x * self.hn2 - y * y * self.vn2;
                if z < 0.0 {
                    return None;
                }
                let d = comb(z.sqrt(), x, y);
                Some(ViewRay {
                    origin: from(d),
                    dir: d,
                    max_dist: aft,
                })
            }
            ViewType::Angular => {
                let x = x * v.horiz / 180.0;
                let y = y * v.vert / 180.0;
                let d = x * x + y * y;
                if d > 1.0 {
                    return None;
                }
                let d = d.sqrt();
                let z = (std::f64::consts::PI * d).cos();
                let s = if d <= FTINY {
                    std::f64::consts::PI
                } else {
                    (1.0 - z * z).sqrt() / d
                };
                let dir = comb(z, x * s, y * s);
                Some(ViewRay {
                    origin: from(dir),
                    dir,
                    max_dist: aft,
                })
            }
            ViewType::Planisphere => {
                let x = x * self.hn2.sqrt();
                let y = y * self.vn2.sqrt();
                let d = x * x + y * y;
                let z = (1.0 - d) / (1.0 + d);
                let dir = comb(z, x * (1.0 + z), y * (1.0 + z));
                Some(ViewRay {
                    origin: from(dir),
                    dir,
                    max_dist: aft,
                })
            }
        }
    }

    /// The image resolution vwrays uses for a requested `x` by `y` and pixel
    /// aspect `pa` (Radiance's `normaspect`; `pa` 0 keeps both sizes).
    pub fn resolution(&self, x: usize, y: usize, pa: f64) -> (usize, usize) {
        let va = self.aspect();
        let (mut xr, mut yr) = (x as f64, y as f64);
        if pa <= FTINY {
            return (x, y);
        }
        if va * xr > pa * yr {
            xr = (yr / va * pa + 0.5).floor();
        } else {
            yr = (xr * va / pa + 0.5).floor();
        }
        (xr as usize, yr as usize)
    }

    /// Every pixel's ray in vwrays' order: scanlines from the top, pixels
    /// left to right, pixel centres; `None` where the pixel has no ray
    /// (vwrays writes zeros there).
    pub fn pixel_rays(&self, xres: usize, yres: usize) -> Vec<Option<ViewRay>> {
        let mut out = Vec::with_capacity(xres * yres);
        for y in (0..yres).rev() {
            for x in 0..xres {
                out.push(self.ray(
                    (x as f64 + 0.5) / xres as f64,
                    (y as f64 + 0.5) / yres as f64,
                ));
            }
        }
        out
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn length(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|c| c * s)
}

fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = length(a);
    (l > 0.0).then(|| scale(a, 1.0 / l))
}
