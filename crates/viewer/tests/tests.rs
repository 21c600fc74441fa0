//! The viewer's server against a small results folder written here: each
//! data route's numbers against the values written (and brute-force sums
//! of them), and the refusals: paths leaving the folder (`..`, encoded
//! `%2e%2e`, a symbolic link), other methods, a foreign `Host`, no CORS.
//! Requests are raw HTTP/1.1 over a `TcpStream`, so nothing normalises a
//! path before the server sees it.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;

use daylight_matrix::io::{write, Format};
use daylight_matrix::{Header, Matrix};
use daylight_viewer::{Bound, Running, Viewer};

const HOURS: usize = 8760;
const SENSORS: usize = 6;

/// The value of sensor `s` at hour `h`: dark at night (hours 0-5 and
/// 19-23 of each day), otherwise a pattern that crosses 100, 300 and
/// 3000 lux.
fn lux(h: usize, s: usize) -> f32 {
    let hod = h % 24;
    if !(6..19).contains(&hod) {
        return 0.0;
    }
    ((h * 7 + s * 131) % 4000) as f32
}

/// A results folder: a 6-sensor grid with its CSV's hours and metrics
/// table (positions, areas), an image, a shading schedule, a glare table.
fn folder(dir: &Path) {
    let mut one = Matrix::zeros(HOURS, SENSORS, 1);
    for h in 0..HOURS {
        for s in 0..SENSORS {
            one.element_mut(h, s)[0] = lux(h, s);
        }
    }
    write(
        dir.join("g.ill.mtx"),
        &one,
        &Header::with_command("test"),
        Format::Float,
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("metrics")).unwrap();
    let mut csv = String::from("sensor,x,y,z,area_m2,da_pct\n");
    for s in 0..SENSORS {
        csv += &format!("{s},{},{},0.8,0.25,{}\n", s % 3, s / 3, s * 10);
    }
    std::fs::write(dir.join("metrics/g.csv"), csv).unwrap();
    std::fs::write(
        dir.join("metrics/summary.json"),
        r#"{"thresholds":{"da_lux":300,"udi_lux":[100,3000]},"notes":["occupancy: 8:00 to 18:00 every day, local standard time"]}"#,
    )
    .unwrap();
    let states: String = (0..HOURS)
        .map(|h| if h % 24 == 12 { "down\n" } else { "up\n" })
        .collect();
    std::fs::write(dir.join("metrics/south.states.csv"), states).unwrap();
    std::fs::write(
        dir.join("glare.csv"),
        "hour,dgp,ev\n12,0.41,1000\n13,0.2,900\n",
    )
    .unwrap();
    // The run's own table of view v: rows named by month, day and hour.
    std::fs::write(
        dir.join("v.glare.csv"),
        "month,day,hour,ev_lux,dgp,mean_luminance,p95_luminance,glare_sources,glare_source_sr\n\
         3,21,12.5,645.61,0.25,145.9,837.3,0,0\n3,21,13.5,600,0.22,140,800,1,0.01\n",
    )
    .unwrap();
    let mut img = daylight_metrics::hdr::HdrImage::new(3, 2, None);
    for (i, p) in img.pixels.iter_mut().enumerate() {
        *p = [i as f32, 1.0, 2.0];
    }
    img.write(dir.join("v_0321_1230.hdr"), &[]).unwrap();
    std::fs::write(dir.join("notes.txt"), "inside\n").unwrap();
}

/// A served folder and, outside it, a secret its symlink points to.
struct Served {
    _dirs: (tempfile::TempDir, tempfile::TempDir),
    running: Running,
}

fn serve() -> Served {
    let root = tempfile::tempdir().unwrap();
    let outside = tempfile::tempdir().unwrap();
    folder(root.path());
    std::fs::write(outside.path().join("secret.txt"), "secret\n").unwrap();
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(outside.path(), root.path().join("leak")).unwrap();
        std::os::unix::fs::symlink(
            outside.path().join("secret.txt"),
            root.path().join("leak.txt"),
        )
        .unwrap();
    }
    let viewer = Viewer::open(root.path(), None).unwrap();
    let bound = Bound::bind(viewer, "127.0.0.1:0".parse().unwrap()).unwrap();
    Served {
        running: bound.spawn(),
        _dirs: (root, outside),
    }
}

struct Reply {
    status: u16,
    head: String,
    body: Vec<u8>,
}

/// One raw request: `line` is sent as the request line's target, unchanged.
fn request(addr: SocketAddr, method: &str, target: &str, host: Option<&str>) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap();
    let host = host.map_or_else(|| addr.to_string(), str::to_string);
    write!(
        s,
        "{method} {target} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    Reply {
        status,
        head,
        body: raw[split + 4..].to_vec(),
    }
}

fn get(addr: SocketAddr, target: &str) -> Reply {
    request(addr, "GET", target, None)
}

fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

#[test]
fn paths_outside_the_folder_are_refused() {
    let s = serve();
    let a = s.running.addr();
    assert_eq!(get(a, "/files/0/notes.txt").status, 200);
    assert_eq!(get(a, "/files/0/notes.txt").body, b"inside\n");
    for target in [
        "/../../etc/passwd",
        "/files/0/../../../../etc/passwd",
        "/files/0/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "/files/0/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd",
        "/files/0/..%2f..%2fetc%2fpasswd",
        "/files/0/%2fetc%2fpasswd",
        "/files/0//etc/passwd",
        "/files/0/metrics/%2e%2e/%2e%2e/x",
        "/files/0/.daylight.lock",
        "/files/1/notes.txt",
        "/api/0/image/..%2fnotes.txt",
        "/api/0/image/notes.txt",
    ] {
        let r = get(a, target);
        assert!(
            r.status == 404 || r.status == 403,
            "{target}: {} {:?}",
            r.status,
            String::from_utf8_lossy(&r.body)
        );
        assert!(!String::from_utf8_lossy(&r.body).contains("root:"));
    }
    #[cfg(unix)]
    {
        assert_eq!(get(a, "/files/0/leak/secret.txt").status, 403);
        assert_eq!(get(a, "/files/0/leak.txt").status, 403);
    }
}

#[test]
fn only_get_from_the_bound_host_and_no_cors() {
    let s = serve();
    let a = s.running.addr();
    assert_eq!(request(a, "POST", "/api/index", None).status, 405);
    assert_eq!(request(a, "PUT", "/files/0/notes.txt", None).status, 405);
    assert_eq!(request(a, "DELETE", "/files/0/notes.txt", None).status, 405);
    // A page of another site whose name resolves to 127.0.0.1.
    assert_eq!(
        request(a, "GET", "/api/index", Some("evil.example:80")).status,
        403
    );
    let local = format!("localhost:{}", a.port());
    assert_eq!(request(a, "GET", "/api/index", Some(&local)).status, 200);
    let r = get(a, "/api/index");
    let head = r.head.to_ascii_lowercase();
    assert!(!head.contains("access-control-allow-origin"), "{head}");
    assert!(
        head.contains("content-security-policy: default-src 'self'"),
        "{head}"
    );
}

#[test]
fn the_index_describes_the_folder() {
    let s = serve();
    let r = get(s.running.addr(), "/api/index");
    assert_eq!(r.status, 200);
    let v: serde_json::Value = serde_json::from_slice(&r.body).unwrap();
    let f = &v["sides"][0];
    let g = &f["grids"][0];
    assert_eq!(g["name"], "g");
    assert_eq!(g["sensors"], SENSORS);
    assert_eq!(g["hours"], HOURS);
    assert_eq!(g["positions"][4], serde_json::json!([1.0, 1.0, 0.8]));
    assert_eq!(g["areas"][0], 0.25);
    assert_eq!(g["metrics"]["da_pct"][5], 50.0);
    // No CSV: a standard year; 21 March 12:30 is day 79, hour 12.
    let h = &f["hours"];
    assert_eq!(h["month"].as_array().unwrap().len(), HOURS);
    let row = 79 * 24 + 12;
    assert_eq!(
        (h["month"][row].clone(), h["day"][row].clone()),
        (3.into(), 21.into())
    );
    assert_eq!(h["occupied"][row], 1);
    assert_eq!(h["occupied"][row - 5], 0);
    assert_eq!(f["views"][0]["name"], "v");
    assert_eq!(f["views"][0]["images"][0]["row"], row);
    assert_eq!(f["states"][0]["group"], "south");
    assert_eq!(f["states"][0]["names"], serde_json::json!(["up", "down"]));
    assert_eq!(f["states"][0]["index"][12], 1);
    assert_eq!(f["glare"][0]["dgp"][12], 0.41);
    assert!(f["glare"][0]["dgp"][11].is_null());
    // The view's table from the run, at its dates' rows.
    assert_eq!(f["glare"][1]["file"], "v.glare.csv");
    assert_eq!(f["glare"][1]["dgp"][row], 0.25);
    assert_eq!(f["glare"][1]["dgp"][row + 1], 0.22);
    assert!(f["glare"][1]["dgp"][row - 1].is_null());
}

#[test]
fn rows_columns_and_passes_match_the_values_written() {
    let s = serve();
    let a = s.running.addr();
    let row = 4000;
    let r = get(a, &format!("/api/0/grid/g/hour/{row}"));
    assert_eq!(r.status, 200);
    let want: Vec<f32> = (0..SENSORS).map(|s| lux(row, s)).collect();
    assert_eq!(f32s(&r.body), want);
    let col = f32s(&get(a, "/api/0/grid/g/sensor/3").body);
    assert_eq!(col, (0..HOURS).map(|h| lux(h, 3)).collect::<Vec<_>>());
    assert_eq!(get(a, &format!("/api/0/grid/g/hour/{HOURS}")).status, 404);
    assert_eq!(get(a, "/api/0/grid/g/sensor/6").status, 404);
    assert_eq!(get(a, "/api/0/grid/nope/sensor/0").status, 404);
    assert_eq!(get(a, "/api/0/grid/g/hour/1?direct=1").status, 404);
    // The share at or above 500 lux and the largest value, per hour
    // (equal areas: the share of sensors).
    let b = f32s(&get(a, "/api/0/grid/g/share?lux=500").body);
    assert_eq!(b.len(), 2 * HOURS);
    for h in 0..HOURS {
        let n = (0..SENSORS).filter(|&s| lux(h, s) >= 500.0).count();
        assert_eq!(b[h], n as f32 / SENSORS as f32, "hour {h}");
        let m = (0..SENSORS).map(|s| lux(h, s)).fold(0.0, f32::max);
        assert_eq!(b[HOURS + h], m);
    }
    // DA, cDA, UDI over the occupied hours (8:00 to 18:00), brute force.
    let m = f32s(&get(a, "/api/0/grid/g/metrics?da=300&low=100&high=3000").body);
    assert_eq!(m.len(), 5 * SENSORS);
    let occ: Vec<usize> = (0..HOURS).filter(|h| (8..18).contains(&(h % 24))).collect();
    for s in 0..SENSORS {
        let e: Vec<f32> = occ.iter().map(|&h| lux(h, s)).collect();
        let frac =
            |f: &dyn Fn(f32) -> bool| e.iter().filter(|&&x| f(x)).count() as f32 / e.len() as f32;
        assert_eq!(m[s], frac(&|x| x >= 300.0));
        let cda = e.iter().map(|&x| (x / 300.0).min(1.0) as f64).sum::<f64>() / e.len() as f64;
        assert!((m[SENSORS + s] as f64 - cda).abs() < 1e-6);
        assert_eq!(m[2 * SENSORS + s], frac(&|x| x < 100.0));
        assert_eq!(m[3 * SENSORS + s], frac(&|x| (100.0..=3000.0).contains(&x)));
        assert_eq!(m[4 * SENSORS + s], frac(&|x| x > 3000.0));
    }
}

#[test]
fn an_image_is_served_as_luminance() {
    let s = serve();
    let r = get(s.running.addr(), "/api/0/image/v_0321_1230.hdr");
    assert_eq!(r.status, 200);
    let w = u32::from_le_bytes(r.body[0..4].try_into().unwrap());
    let h = u32::from_le_bytes(r.body[4..8].try_into().unwrap());
    assert_eq!((w, h), (3, 2));
    let l = f32s(&r.body[8..]);
    // Radiance's luminance of the RGBE-rounded pixels.
    let img =
        daylight_metrics::hdr::HdrImage::read(s._dirs.0.path().join("v_0321_1230.hdr")).unwrap();
    for (i, p) in img.pixels.iter().enumerate() {
        let want = 179.0
            * (0.265_074_126 * p[0] as f64
                + 0.670_114_631 * p[1] as f64
                + 0.064_811_243 * p[2] as f64);
        assert!((l[i] as f64 - want).abs() < 1e-3 * want, "{} {want}", l[i]);
    }
    // Pixel 5 of [5, 1, 2]: about 179 (0.265 * 5 + 0.670 + 0.130) = 380.
    assert!((l[5] - 380.3).abs() < 3.0, "{}", l[5]);
}

#[test]
fn the_page_is_served_and_stops_cleanly() {
    let s = serve();
    let a = s.running.addr();
    let r = get(a, "/");
    assert_eq!(r.status, 200);
    assert!(String::from_utf8_lossy(&r.body).contains("<script src=\"/app.js\">"));
    assert_eq!(get(a, "/app.js").status, 200);
    assert_eq!(get(a, "/app.css").status, 200);
    s.running.stop().unwrap();
    assert!(TcpStream::connect(a).is_err(), "still listening after stop");
}

#[test]
fn a_second_folder_is_served_beside_the_first() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    folder(a.path());
    folder(b.path());
    // The other folder: every value doubled.
    let mut two = Matrix::zeros(HOURS, SENSORS, 1);
    for h in 0..HOURS {
        for s in 0..SENSORS {
            two.element_mut(h, s)[0] = 2.0 * lux(h, s);
        }
    }
    write(
        b.path().join("g.ill.mtx"),
        &two,
        &Header::with_command("test"),
        Format::Float,
    )
    .unwrap();
    let viewer = Viewer::open(a.path(), Some(b.path())).unwrap();
    assert_eq!(viewer.folders().count(), 2);
    let running = Bound::bind(viewer, "127.0.0.1:0".parse().unwrap())
        .unwrap()
        .spawn();
    let addr = running.addr();
    let v: serde_json::Value = serde_json::from_slice(&get(addr, "/api/index").body).unwrap();
    assert_eq!(v["sides"].as_array().unwrap().len(), 2);
    let row = 4000;
    let first = f32s(&get(addr, &format!("/api/0/grid/g/hour/{row}")).body);
    let second = f32s(&get(addr, &format!("/api/1/grid/g/hour/{row}")).body);
    for s in 0..SENSORS {
        assert_eq!(second[s], 2.0 * first[s]);
    }
    assert_eq!(get(addr, "/files/1/notes.txt").status, 200);
    assert_eq!(get(addr, "/api/2/grid/g/hour/0").status, 404);
    running.stop().unwrap();
}

#[test]
fn an_image_without_a_view_has_no_glare_and_one_with_a_view_has() {
    let s = serve();
    let a = s.running.addr();
    // The test image has no VIEW= line: an error naming the file.
    let r = get(a, "/api/0/glare/v_0321_1230.hdr");
    assert_eq!(r.status, 500);
    assert!(String::from_utf8_lossy(&r.body).contains("VIEW"));
    assert_eq!(get(a, "/api/0/glare/notes.txt").status, 404);
    // A fisheye of a dim room with one bright 8 x 8 patch: one source,
    // as daylight_metrics evaluates it.
    let view =
        daylight_scene::view::View::from_args("-vth -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180")
            .unwrap();
    let mut img = daylight_metrics::hdr::HdrImage::new(64, 64, Some(view));
    for (i, p) in img.pixels.iter_mut().enumerate() {
        let (x, y) = (i % 64, i / 64);
        *p = if (28..36).contains(&x) && (20..28).contains(&y) {
            [200.0; 3]
        } else {
            [0.5; 3]
        };
    }
    let dir = s._dirs.0.path();
    img.write(dir.join("w_0321_1230.hdr"), &[]).unwrap();
    drop(s.running);
    let viewer = Viewer::open(dir, None).unwrap();
    let running = Bound::bind(viewer, "127.0.0.1:0".parse().unwrap())
        .unwrap()
        .spawn();
    let r = get(running.addr(), "/api/0/glare/w_0321_1230.hdr");
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let v: serde_json::Value = serde_json::from_slice(&r.body).unwrap();
    let back = daylight_metrics::hdr::HdrImage::read(dir.join("w_0321_1230.hdr")).unwrap();
    let want = daylight_metrics::glare::evaluate_image(
        &back,
        None,
        &daylight_metrics::glare::GlareOptions::default(),
    )
    .unwrap();
    assert_eq!(v["dgp"].as_f64().unwrap(), want.dgp);
    assert_eq!(v["sources"].as_array().unwrap().len(), want.sources.len());
    assert!(!want.sources.is_empty());
    // The source's centroid is the patch's centre (pixels from the top left).
    let (x, y) = (
        v["sources"][0]["x"].as_f64().unwrap(),
        v["sources"][0]["y"].as_f64().unwrap(),
    );
    assert!((x - 32.0).abs() < 1.0 && (y - 24.0).abs() < 1.0, "{x} {y}");
}
