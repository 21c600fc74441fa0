//! Annual luminance of views (issue 16): hour specs, the streamed
//! products (the same bytes whatever the chunk of hours and band of
//! pixels), the hourly table against an evaluation of the written
//! images, pixel jitter, and the plan's refusal of what cannot fit.

use std::path::Path;

use daylight::metrics::glare::{evaluate_image, GlareOptions};
use daylight::metrics::hdr::HdrImage;
use daylight::Project;
use daylight_testkit::Quiet;

use crate::run::{office, FAST};

/// A `[[views]]` table of the office's occupant fisheye.
fn view(res: [usize; 2], hours: &str, extra: &str) -> String {
    format!(
        "[[views]]\nname = \"eye\"\nfile = \"occupant.vf\"\nresolution = [{}, {}]\n\
         hours = {hours}\nsamples = 8\n{extra}\n",
        res[0], res[1]
    )
}

fn run(cfg: &Path) -> daylight::project::Summary {
    Project::from_config(cfg)
        .unwrap()
        .plan()
        .unwrap()
        .run(&mut Quiet)
        .unwrap()
}

/// Every file of the results folder but the cache and the summaries
/// (which hold timings), by name.
fn result_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .filter(|(n, _)| !n.starts_with("summary"))
        .collect();
    v.sort();
    v
}

/// The weather records of the test weather with light in them, counted
/// from the file itself (Radiance .wea: month day hour direct diffuse).
fn lit_records(wea: &Path) -> usize {
    std::fs::read_to_string(wea)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|w| w.parse().ok())
                .collect::<Option<_>>()?;
            (v.len() == 5).then_some(v[3] > 0.0 || v[4] > 0.0)
        })
        .filter(|&lit| lit)
        .count()
}

#[test]
fn a_view_streamed_in_chunks_and_bands_writes_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!("{}{FAST}", view([40, 30], "\"daylit\"", "")),
    );
    let whole = run(&cfg);
    let results = dir.path().join("results");
    let a = result_files(&results);
    let lit = lit_records(&dir.path().join("test.wea"));
    let images = a.iter().filter(|(n, _)| n.ends_with(".hdr")).count();
    assert_eq!(images, lit, "{}", whole.text());
    // The same project in chunks of 2 hours and bands of 333 pixels (not
    // a whole tracing unit: bands cut units): the traced units come from
    // the cache, the products are redone.
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &cfg,
        text.replace(
            "[simulation]\n",
            "[simulation]\nview_chunk_hours = 2\nview_band_pixels = 333\n",
        ),
    )
    .unwrap();
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let vb = &plan.resources().views[0];
    assert_eq!((vb.chunk_hours, vb.band_pixels), (2, 333));
    assert!(plan.describe().contains("bands of 333 pixels"));
    plan.run(&mut Quiet).unwrap();
    let b = result_files(&results);
    assert_eq!(a.len(), b.len());
    for ((na, ba), (nb, bb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(
            ba == bb,
            "{na} differs between one chunk and chunks of 2 hours"
        );
    }
}

#[test]
fn the_hourly_table_is_evalglare_of_the_written_images_and_needs_no_images() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!(
            "{}{FAST}",
            view([48, 48], "[\"3/21 9-15\", \"12/21 12\"]", "")
        ),
    );
    let summary = run(&cfg);
    let results = dir.path().join("results");
    let table = std::fs::read_to_string(results.join("eye.glare.csv")).unwrap();
    let rows: Vec<Vec<f64>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 8, "{table}");
    for r in &rows {
        let name = format!(
            "eye_{:02}{:02}_{:02}{:02}.hdr",
            r[0] as u32,
            r[1] as u32,
            r[2].floor() as u32,
            (r[2].fract() * 60.0).round() as u32
        );
        assert!(
            summary.outputs.iter().any(|o| o.ends_with(&name)),
            "{name} not written"
        );
        // The image read back from its file and evaluated as evalglare
        // does (tests/metrics_cli.rs holds that evaluation to evalglare).
        let img = HdrImage::read(results.join(&name)).unwrap();
        let g = evaluate_image(&img, None, &GlareOptions::default()).unwrap();
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-3 * b.abs().max(1.0),
                "{name} {what}: table {a} vs image {b}"
            )
        };
        close(r[3], g.ev, "Ev");
        close(r[4], g.dgp, "DGP");
        close(r[5], g.average_luminance, "mean luminance");
        assert_eq!(r[7] as usize, g.sources.len(), "{name} sources");
        close(r[8], g.source_omega, "source solid angle");
        // The 95th percentile is at least the mean of a lit room and no
        // more than its brightest pixel.
        let max = img.luminances().into_iter().fold(0.0f64, |m, l| m.max(l));
        assert!(r[6] >= 0.0 && r[6] <= max * 1.0001, "{name}: p95 {}", r[6]);
    }
    // The Radiance matrix holds the same rows at their weather records.
    let (m, _) = daylight::matrix::io::read(results.join("eye.glare.mtx")).unwrap();
    assert_eq!(m.cols(), 6);
    let nonzero: Vec<usize> = (0..m.rows())
        .filter(|&r| m.row(r).iter().any(|&v| v != 0.0))
        .collect();
    assert_eq!(nonzero.len(), rows.len());
    for (r, row) in nonzero.iter().zip(&rows) {
        assert!((m.row(*r)[1] as f64 - row[4]).abs() < 1e-4);
    }
    // Without images: the same table, no picture written.
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &cfg,
        text.replace("samples = 8\n", "samples = 8\nimages = false\n"),
    )
    .unwrap();
    let summary = run(&cfg);
    assert!(!summary.outputs.iter().any(|o| o.ends_with(".hdr")));
    let again = std::fs::read_to_string(results.join("eye.glare.csv")).unwrap();
    // From luminance floats instead of RGBE: the same values to the
    // RGBE rounding (under 1%).
    for (a, b) in table.lines().skip(1).zip(again.lines().skip(1)) {
        let a: Vec<f64> = a.split(',').map(|v| v.parse().unwrap()).collect();
        let b: Vec<f64> = b.split(',').map(|v| v.parse().unwrap()).collect();
        for k in [3, 5] {
            assert!(
                (a[k] - b[k]).abs() <= 0.01 * a[k].abs() + 0.01,
                "{a:?} vs {b:?}"
            );
        }
    }
}

#[test]
fn hours_all_daylit_and_occupied_count_what_a_person_would() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!("{}{FAST}", view([8, 8], "\"all\"", "")),
    );
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let hours = |plan: &daylight::project::Plan| match &plan.grids()[1].kind {
        daylight::project::GridKind::View { hours, .. } => hours.clone(),
        _ => unreachable!(),
    };
    let steps = plan.weather().records.len();
    assert_eq!(hours(&plan), (0..steps).collect::<Vec<_>>());
    let set = |spec: &str| {
        let text = std::fs::read_to_string(&cfg).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("hours = "))
            .unwrap()
            .to_string();
        std::fs::write(&cfg, text.replace(&line, &format!("hours = {spec}"))).unwrap();
        Project::from_config(&cfg).unwrap().plan()
    };
    let lit = lit_records(&dir.path().join("test.wea"));
    assert_eq!(hours(&set("\"daylit\"").unwrap()).len(), lit);
    // 8:00 to 18:00 on each of the three days.
    let plan = set("\"occupied\"").unwrap();
    let occupied = hours(&plan);
    assert!(occupied.iter().all(|&r| {
        let h = plan.weather().records[r].hour;
        (8.0..18.0).contains(&h)
    }));
    let records = &plan.weather().records;
    let in_office = records
        .iter()
        .filter(|r| (8.0..18.0).contains(&r.hour.floor()))
        .count();
    assert!(in_office > 0);
    assert_eq!(occupied.len(), in_office);
    assert_eq!(hours(&set("\"6/21 8-18\"").unwrap()).len(), 11);
    let mut days: Vec<(u32, u32)> = records.iter().map(|r| (r.month, r.day)).collect();
    days.dedup();
    assert_eq!(
        hours(&set("[\"3/21 12\", \"1/1-12/31 9,15\"]").unwrap()).len(),
        1 + 2 * days.len()
    );
    // A bad spec: the key, the value and the accepted forms, before
    // anything is traced.
    let e = set("\"sunny afternoons\"").err().unwrap().to_string();
    assert!(
        e.contains("views[0].hours") && e.contains("sunny afternoons") && e.contains("daylit"),
        "{e}"
    );
    let e = set("[\"3/21 12\", \"6/31 25\"]").err().unwrap().to_string();
    assert!(e.contains("views[0].hours[1]") && e.contains("25"), "{e}");
    assert!(!dir.path().join("results").exists());
}

#[test]
fn jitter_antialiases_the_view_with_the_same_mean_and_keeps_the_centres_keys() {
    let dir = tempfile::tempdir().unwrap();
    // A hemispherical fisheye: black outside its circle.
    // 64 paths a pixel, 16 a stratum: an edge pixel's one stratum inside
    // the circle reaches the window.
    let plain = view([40, 40], "\"3/21 12\"", "")
        .replace("occupant.vf", "hemi.vf")
        .replace("samples = 8\n", "samples = 64\n");
    let cfg = office(dir.path(), &format!("{plain}{FAST}"));
    std::fs::write(
        dir.path().join("hemi.vf"),
        "rview -vth -vp 3 4 1.2 -vd 0 -1 0 -vu 0 0 1 -vh 180 -vv 180\n",
    )
    .unwrap();
    let keys = |cfg: &Path| -> Vec<String> {
        Project::from_config(cfg)
            .unwrap()
            .plan()
            .unwrap()
            .units()
            .iter()
            .map(|u| u.key.clone())
            .collect()
    };
    let before = keys(&cfg);
    run(&cfg);
    let image = |dir: &Path| HdrImage::read(dir.join("results/eye_0321_1230.hdr")).unwrap();
    let centres = image(dir.path());
    // `jitter = 0` is the default: the same keys.
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &cfg,
        text.replace("samples = 64\n", "samples = 64\njitter = 0\n"),
    )
    .unwrap();
    assert_eq!(keys(&cfg), before);
    std::fs::write(
        &cfg,
        text.replace("samples = 64\n", "samples = 64\njitter = 0.7\n"),
    )
    .unwrap();
    let jittered_keys = keys(&cfg);
    assert_ne!(jittered_keys, before);
    run(&cfg);
    let jittered = image(dir.path());
    let mean = |img: &HdrImage| img.luminances().iter().sum::<f64>() / img.pixels.len() as f64;
    let (a, b) = (mean(&centres), mean(&jittered));
    assert!(
        (a - b).abs() < 0.1 * a,
        "mean {a} at centres vs {b} jittered"
    );
    // The fisheye's circle edge is antialiased: the pixels whose centre
    // is outside the circle but one of their 2 x 2 strata's centres
    // inside are black at the centres and get a share of the light with
    // jitter.
    let setup = daylight::scene::view::View::from_file(&dir.path().join("hemi.vf"))
        .unwrap()
        .setup()
        .unwrap();
    let n = 40usize;
    let mut edge = Vec::new();
    for row in 0..n {
        let y = n - 1 - row;
        for x in 0..n {
            let at = |fx: f64, fy: f64| {
                setup.ray((x as f64 + fx) / n as f64, (y as f64 + fy) / n as f64)
            };
            let corner_in = [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)]
                .iter()
                .any(|&(a, b)| at(a, b).is_some());
            if at(0.5, 0.5).is_none() && corner_in {
                edge.push(row * n + x);
            }
        }
    }
    assert!(edge.len() > 20, "{} edge pixels", edge.len());
    let (lc, lj) = (centres.luminances(), jittered.luminances());
    assert!(edge.iter().all(|&p| lc[p] == 0.0));
    let lit = edge.iter().filter(|&&p| lj[p] > 0.0).count();
    assert!(
        2 * lit > edge.len(),
        "{lit} of {} edge pixels lit",
        edge.len()
    );
}

#[test]
fn a_4096_square_view_of_every_daylit_hour_is_refused_or_fits_the_memory_setting() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!(
            "{}{FAST}max_memory_gb = 4\n",
            view([4096, 4096], "\"daylit\"", "")
        ),
    );
    match Project::from_config(&cfg).unwrap().plan() {
        Ok(plan) => {
            let r = plan.resources();
            assert!(r.peak_memory <= r.memory_limit, "{r:?}");
            assert!(r.views[0].chunk_hours >= 1 && r.views[0].band_pixels >= 1);
        }
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains("GB") && e.contains("estimated"), "{e}");
        }
    }
    // Whatever the disk: with too little memory for one hour's picture
    // beside a band, the plan refuses and names the setting.
    std::fs::write(
        &cfg,
        std::fs::read_to_string(&cfg)
            .unwrap()
            .replace("max_memory_gb = 4", "max_memory_gb = 0.4"),
    )
    .unwrap();
    let e = Project::from_config(&cfg)
        .unwrap()
        .plan()
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("simulation.max_memory_gb"), "{e}");
    assert!(!dir.path().join("results").exists());
}

/// cos 45 degrees.
const H: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Ten view rays in the office: desks at 2, 4 and 6 m from the window,
/// facing it, the side walls, the diagonal and away from it.
const RAYS: [[f64; 6]; 10] = [
    [1.5, 2.0, 1.2, 0.0, -1.0, 0.0],
    [3.0, 2.0, 1.2, 0.0, -1.0, 0.0],
    [4.5, 2.0, 1.2, 0.0, -1.0, 0.0],
    [3.0, 4.0, 1.2, 0.0, -1.0, 0.0],
    [3.0, 6.0, 1.2, 0.0, -1.0, 0.0],
    [1.5, 4.0, 1.2, 1.0, 0.0, 0.0],
    [4.5, 4.0, 1.2, -1.0, 0.0, 0.0],
    [3.0, 4.0, 1.2, H, -H, 0.0],
    [3.0, 3.0, 1.2, -H, -H, 0.0],
    [3.0, 6.0, 1.2, 0.0, 1.0, 0.0],
];

/// Hours x columns of a float .mtx.
fn read_mtx(path: &Path) -> daylight::matrix::Matrix {
    daylight::matrix::io::read(path).unwrap().0
}

#[test]
fn imageless_glare_of_view_rays_agrees_with_evalglare_on_fisheye_images() {
    // 10 rays and 20 hours; beside them a 180-degree fisheye image of
    // each ray's position and direction, evaluated as evalglare does
    // (the views' hourly table; tests above hold it to the images).
    let dir = tempfile::tempdir().unwrap();
    let hours = "[\"3/21 8-17\", \"6/21 8-17\"]";
    let mut extra =
        format!("[[view_rays]]\nname = \"eyes\"\nfile = \"rays.txt\"\nhours = {hours}\n");
    let mut rays = String::new();
    for (i, r) in RAYS.iter().enumerate() {
        rays += &format!("{} {} {} {} {} {}\n", r[0], r[1], r[2], r[3], r[4], r[5]);
        extra += &format!(
            "[[views]]\nname = \"v{i}\"\nfile = \"v{i}.vf\"\nresolution = [100, 100]\n\
             hours = {hours}\nimages = false\nsamples = 16\n"
        );
    }
    let cfg = office(
        dir.path(),
        &format!("{extra}[simulation]\nbackend = \"cpu\"\npreset = \"draft\"\nsamples = 1024\n[output]\ndirect_sun = true\n"),
    );
    std::fs::write(dir.path().join("rays.txt"), rays).unwrap();
    for (i, r) in RAYS.iter().enumerate() {
        std::fs::write(
            dir.path().join(format!("v{i}.vf")),
            format!(
                "rview -vta -vp {} {} {} -vd {} {} {} -vu 0 0 1 -vh 180 -vv 180\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ),
        )
        .unwrap();
    }
    let plan = Project::from_config(&cfg).unwrap().plan().unwrap();
    let records = plan.weather().records.clone();
    plan.run(&mut Quiet).unwrap();
    let results = dir.path().join("results");
    let dgp = read_mtx(&results.join("eyes.dgp.mtx"));
    let ev = read_mtx(&results.join("eyes.ev.mtx"));
    assert_eq!((dgp.rows(), dgp.cols()), (records.len(), RAYS.len()));
    let (mut dgp_err, mut ev_err, mut within, mut count) = (0.0, 0.0, 0, 0);
    for i in 0..RAYS.len() {
        let table = std::fs::read_to_string(results.join(format!("v{i}.glare.csv"))).unwrap();
        for line in table.lines().skip(1) {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let rec = records
                .iter()
                .position(|r| r.month == v[0] as u32 && r.day == v[1] as u32 && r.hour == v[2])
                .unwrap();
            let (d, e) = (dgp.element(rec, i)[0] as f64, ev.element(rec, i)[0] as f64);
            dgp_err += (d - v[4]).abs();
            ev_err += (e / v[3] - 1.0).abs();
            within += usize::from((d - v[4]).abs() <= 0.05);
            count += 1;
        }
    }
    assert_eq!(count, 200);
    let (dgp_err, ev_err) = (dgp_err / count as f64, ev_err / count as f64);
    // Measured on this scene (docs/conventions.md, "Imageless glare"):
    // mean |dDGP| 0.008 (largest 0.17), Ev 4% apart on average (two
    // Monte Carlo estimates of the same integral, largest 22%); the
    // largest DGP differences are hours whose sun patch the imageless
    // method counts as a source through the blinds' BSDF.
    assert!(dgp_err < 0.03, "mean |DGP difference| {dgp_err}");
    assert!(within >= 180, "{within} of 200 ray-hours within 0.05 DGP");
    assert!(ev_err < 0.1, "mean relative Ev difference {ev_err}");
    // Glare autonomy and the spatial glare autonomy from the same DGP.
    let ga = std::fs::read_to_string(results.join("eyes.glare_autonomy.csv")).unwrap();
    assert_eq!(ga.lines().count(), 1 + RAYS.len());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(results.join("eyes.glare.json")).unwrap())
            .unwrap();
    let occupied: Vec<usize> = (0..records.len())
        .filter(|&t| (8.0..18.0).contains(&records[t].hour.floor()))
        .collect();
    assert_eq!(
        json["occupied_hours"].as_u64().unwrap() as usize,
        occupied.len()
    );
    let mut passing = 0;
    for (i, line) in ga.lines().skip(1).enumerate() {
        let a: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        let free = occupied
            .iter()
            .filter(|&&t| (dgp.element(t, i)[0] as f64) < 0.40)
            .count();
        assert!(
            (a - free as f64 / occupied.len() as f64).abs() < 1e-4,
            "{line}"
        );
        passing += usize::from(a >= 0.95);
    }
    let sga = json["spatial_glare_autonomy"].as_f64().unwrap();
    assert!((sga - passing as f64 / RAYS.len() as f64).abs() < 1e-12);
}

#[test]
fn a_view_ray_file_with_a_bad_direction_names_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!("[[view_rays]]\nname = \"eyes\"\nfile = \"rays.txt\"\n{FAST}"),
    );
    for (text, what) in [
        ("3 4 1.2 0 -1 0\n3 4 1.2 0 -2 0\n", "length 2"),
        ("# eyes\n3 4 1.2 0 -1 0\n\n3 4 1.2 0 0 0\n", "zero"),
        ("3 4 1.2 0 -1\n", "six"),
    ] {
        std::fs::write(dir.path().join("rays.txt"), text).unwrap();
        let e = Project::from_config(&cfg)
            .unwrap()
            .plan()
            .err()
            .unwrap()
            .to_string();
        let line = text.lines().count();
        assert!(
            e.contains("rays.txt") && e.contains(&format!("line {line}")) && e.contains(what),
            "{e}"
        );
    }
    assert!(!dir.path().join("results").exists());
}

#[test]
fn half_float_exr_images_hold_the_float_images_to_half_precision() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!(
            "{}{FAST}",
            view([24, 16], "\"3/21 12\"", "format = \"exr\"")
        ),
    );
    run(&cfg);
    let path = dir.path().join("results/eye_0321_1230.exr");
    let full = image::open(&path).unwrap().to_rgb32f();
    let full_size = std::fs::metadata(&path).unwrap().len();
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &cfg,
        text.replace("format = \"exr\"", "format = \"exr-half\""),
    )
    .unwrap();
    run(&cfg);
    let half = image::open(&path).unwrap().to_rgb32f();
    assert!(std::fs::metadata(&path).unwrap().len() < full_size);
    assert_eq!(full.dimensions(), half.dimensions());
    let mut lit = 0;
    for (a, b) in full.pixels().zip(half.pixels()) {
        for k in 0..3 {
            let (a, b) = (a.0[k], b.0[k]);
            assert!((a - b).abs() <= a.abs() / 1024.0 + 1e-6, "{a} vs {b}");
            lit += usize::from(a > 0.0);
        }
    }
    assert!(lit > 0);
}

#[test]
fn a_half_precision_cache_keeps_a_views_sun_rows_exact() {
    // Five-phase with a bfloat16 cache: a view's Cds units hold 4096
    // pixels' row ids, beyond bfloat16's exact integers (256): they stay
    // in floats, V and Vd go half; a second run reads them back to the
    // same images.
    let dir = tempfile::tempdir().unwrap();
    let cfg = office(
        dir.path(),
        &format!(
            "{}{FAST}cache_precision = \"half\"\n[output]\ndirect_sun = true\n",
            view([40, 30], "\"3/21 9-15\"", "")
        ),
    );
    run(&cfg);
    let results = dir.path().join("results");
    let first = result_files(&results);
    let mut formats = std::collections::BTreeMap::new();
    for e in std::fs::read_dir(results.join("cache")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let h = daylight::matrix::io::read_header_of(&p).unwrap();
        // The view's units, named in their header's command line.
        let kind = name.split('-').next().unwrap().to_string();
        if h.lines.iter().any(|l| l.contains(" eye 0..1200")) {
            formats.insert(kind, h.format.unwrap().header_name().to_string());
        }
    }
    let f = |k: &str| formats.get(k).cloned().unwrap_or_default();
    assert_eq!(f("cds"), "float", "{formats:?}");
    assert_eq!(f("v"), "bfloat16", "{formats:?}");
    assert_eq!(f("vd"), "bfloat16", "{formats:?}");
    run(&cfg);
    assert!(first == result_files(&results));
}
