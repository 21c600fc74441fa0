//! Scene geometry as text for people and for other tools: a summary of a
//! scene ([`SceneInfo`]: primitives by type, triangles, what gave none,
//! bounds, the BVH), rays one per line as vwrays and rtrace read them
//! ([`write_view_rays`], [`write_sensor_rays`]), and Klems window samples
//! as genklemsamp prints them ([`write_window_samples`]).

use std::fmt;
use std::io::{self, Write};
use std::time::Instant;

use daylight_scene::sensors::Sensor;
use daylight_scene::view::ViewSetup;
use daylight_scene::Scene;

use crate::klems::WindowSample;
use crate::{mesh_scene, Accel, Quality, Tessellation};

/// What `daylight scene info` reports about a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneInfo {
    /// Files read.
    pub files: usize,
    /// Primitives by type word, sorted by type.
    pub counts: Vec<(String, usize)>,
    /// Triangles of the default tessellation.
    pub triangles: usize,
    /// Surfaces that gave no triangles: `kind name (file:line): why`.
    pub skipped: Vec<String>,
    /// Lowest and highest corner of the triangles' box (none without
    /// triangles).
    pub bounds: Option<([f64; 3], [f64; 3])>,
    /// BVH nodes (medium quality) and seconds to build it.
    pub bvh: Option<(usize, f64)>,
}

impl SceneInfo {
    /// Tessellates `scene` (default tessellation), measures its bounds and
    /// builds its BVH (medium quality), timing the build.
    pub fn of(scene: &Scene) -> SceneInfo {
        let mesh = mesh_scene(scene, &Tessellation::default());
        let skipped = mesh
            .skipped
            .iter()
            .map(|(i, why)| {
                let p = &scene.primitives[*i];
                format!("{} {} ({}): {why}", p.kind, p.name, p.location)
            })
            .collect();
        let (mut bounds, mut bvh) = (None, None);
        if !mesh.triangles.is_empty() {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for t in &mesh.triangles {
                for v in &t.v {
                    for k in 0..3 {
                        lo[k] = lo[k].min(v[k]);
                        hi[k] = hi[k].max(v[k]);
                    }
                }
            }
            bounds = Some((lo, hi));
            let t0 = Instant::now();
            let accel = Accel::build(&mesh, Quality::Medium);
            bvh = Some((accel.node_count(), t0.elapsed().as_secs_f64()));
        }
        SceneInfo {
            files: scene.files.len(),
            counts: scene.counts(),
            triangles: mesh.triangles.len(),
            skipped,
            bounds,
            bvh,
        }
    }
}

impl fmt::Display for SceneInfo {
    /// The report, one item per line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "files: {}", self.files)?;
        for (k, n) in &self.counts {
            writeln!(f, "  {k:<12} {n}")?;
        }
        writeln!(f, "triangles: {}", self.triangles)?;
        for s in &self.skipped {
            writeln!(f, "  skipped {s}")?;
        }
        if let Some((lo, hi)) = &self.bounds {
            writeln!(f, "bounds: {lo:?} .. {hi:?}")?;
        }
        if let Some((nodes, secs)) = self.bvh {
            writeln!(f, "bvh: {nodes} nodes in {secs:.3} s")?;
        }
        Ok(())
    }
}

/// The pixel rays of `view` at `xres x yres`, as `vwrays -ff` prints them
/// in text: origin and direction (scaled to the aft plane's distance when
/// there is one) in `%e` form, one pixel per line in vwrays order; `0 0 0
/// 0 0 0` for pixels outside a fisheye's circle.
pub fn write_view_rays(
    out: &mut dyn Write,
    view: &ViewSetup,
    xres: usize,
    yres: usize,
) -> io::Result<()> {
    for ray in view.pixel_rays(xres, yres) {
        match ray {
            Some(r) => {
                let l = if r.max_dist > 0.0 { r.max_dist } else { 1.0 };
                let [a, b, c] = r.origin;
                let [d, e, f] = r.dir.map(|k| k * l);
                writeln!(out, "{a:e} {b:e} {c:e} {d:e} {e:e} {f:e}")?;
            }
            None => writeln!(out, "0 0 0 0 0 0")?,
        }
    }
    Ok(())
}

/// One ray per sensor (its position, its direction normalised, as f32),
/// one per line.
pub fn write_sensor_rays(out: &mut dyn Write, sensors: &[Sensor]) -> io::Result<()> {
    for r in crate::rays::sensor_rays(sensors) {
        let [a, b, c] = r.origin;
        let [d, e, f] = r.dir;
        writeln!(out, "{a} {b} {c} {d} {e} {f}")?;
    }
    Ok(())
}

/// Window samples as genklemsamp prints them: origin, direction and Klems
/// patch index, one sample per line.
pub fn write_window_samples(out: &mut dyn Write, samples: &[WindowSample]) -> io::Result<()> {
    for w in samples {
        let [a, b, c] = w.origin;
        let [d, e, f] = w.dir;
        writeln!(out, "{a} {b} {c} {d} {e} {f} {}", w.patch)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use daylight_scene::{parse_str, ParseOptions};
    use std::path::Path;

    const ROOM: &str = "void plastic grey 0 0 5 .5 .5 .5 0 0
grey polygon floor 0 0 12 0 0 0 2 0 0 2 3 0 0 3 0
grey sphere ball 0 0 4 1 1 1 0.5
";

    #[test]
    fn info_counts_triangles_and_bounds() {
        let s = parse_str(ROOM, Path::new("room.rad"), &ParseOptions::default()).unwrap();
        let info = SceneInfo::of(&s);
        assert_eq!(info.counts.len(), 3);
        assert!(info.triangles > 2);
        let (lo, hi) = info.bounds.unwrap();
        assert_eq!((lo[2], hi[0], hi[1]), (0.0, 2.0, 3.0));
        let text = info.to_string();
        assert!(text.starts_with("files: 0\n  plastic      1\n"), "{text}");
        assert!(text.contains("\nbvh: "), "{text}");
    }

    #[test]
    fn polygons_by_name_and_an_error_naming_a_missing_one() {
        let s = parse_str(ROOM, Path::new("room.rad"), &ParseOptions::default()).unwrap();
        assert_eq!(s.polygon("floor").unwrap().len(), 4);
        let e = s.polygon("window").unwrap_err().to_string();
        assert_eq!(e, "no polygon named \"window\"");
    }

    #[test]
    fn rays_one_per_line() {
        let sensors =
            daylight_scene::sensors::parse_pts("1 2 3 0 0 2\n", Path::new("s.pts")).unwrap();
        let mut out = Vec::new();
        write_sensor_rays(&mut out, &sensors).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), "1 2 3 0 0 1\n");
        let samples = [WindowSample {
            origin: [0.5, 0.0, 1.0],
            dir: [0.0, 1.0, 0.0],
            patch: 7,
        }];
        let mut out = Vec::new();
        write_window_samples(&mut out, &samples).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), "0.5 0 1 0 1 0 7\n");
    }
}
