//! `daylight view` end to end (issue 18): the binary serving the office's
//! results, driven in a real headless browser (Debian's `chromium`)
//! through the DevTools protocol over a websocket: the page loads with no
//! console error or exception, the plan, its legend and the temporal map
//! are drawn (their pixels, from screenshots), a click on the temporal map
//! sets the hour (the plan and the view's image change where they
//! should), the luminance image of the chosen hour is shown; the time to
//! first picture is printed. Also: `--bind` off loopback warns, and
//! Ctrl-C (SIGINT) stops the server cleanly.
//!
//! Without a chromium the browser test prints a skip line and passes,
//! unless `DAYLIGHT_REQUIRE_BROWSER=1` (CI), where it fails.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use daylight::project::config::BackendName;
use daylight::Project;
use daylight_testkit::Quiet;
use serde_json::{json, Value};

/// The browser: `$CHROMIUM`, else `chromium` or `chromium-browser` on PATH.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["chromium", "chromium-browser"].map(|n| d.join(n)))
        .find(|p| p.is_file())
}

/// `daylight view ARGS`, its first line of standard output (the URL line).
struct View {
    child: Child,
    url: String,
    stdout: BufReader<std::process::ChildStdout>,
}

fn view(args: &[&str]) -> View {
    let mut child = Command::new(env!("CARGO_BIN_EXE_daylight"))
        .arg("view")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    View { child, url, stdout }
}

impl Drop for View {
    /// A test that failed leaves no server behind.
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl View {
    /// Ctrl-C: SIGINT, then the exit status and the rest of its output.
    fn interrupt(mut self) -> (std::process::ExitStatus, String, String) {
        let ok = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(ok.success());
        let status = self.child.wait().unwrap();
        let mut out = String::new();
        self.stdout.read_to_string(&mut out).unwrap();
        let mut err = String::new();
        self.child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        (status, out, err)
    }
}

#[test]
fn view_off_loopback_warns_and_ctrl_c_stops_it() {
    let dir = tempfile::tempdir().unwrap();
    let v = view(&[
        dir.path().to_str().unwrap(),
        "--port",
        "0",
        "--bind",
        "0.0.0.0",
    ]);
    assert!(v.url.starts_with("http://0.0.0.0:"), "{}", v.url);
    let (status, out, err) = v.interrupt();
    assert!(status.success(), "{status:?} {err}");
    assert!(err.contains("warning: listening on 0.0.0.0"), "{err}");
    assert!(out.contains("stopped"), "{out}");
    // Loopback by default, and no warning.
    let v = view(&[dir.path().to_str().unwrap(), "--port", "0"]);
    assert!(v.url.starts_with("http://127.0.0.1:"), "{}", v.url);
    let (status, _, err) = v.interrupt();
    assert!(status.success());
    assert!(!err.contains("warning"), "{err}");
}

/// A DevTools protocol connection to one page.
struct Cdp {
    ws: tungstenite::WebSocket<TcpStream>,
    next: u64,
    /// Console errors, exceptions and error log entries seen so far.
    errors: Vec<String>,
}

impl Cdp {
    fn connect(ws_url: &str) -> Cdp {
        let host = ws_url
            .trim_start_matches("ws://")
            .split('/')
            .next()
            .unwrap()
            .to_string();
        let stream = TcpStream::connect(&host).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .unwrap();
        let (ws, _) = tungstenite::client(ws_url, stream).unwrap();
        Cdp {
            ws,
            next: 0,
            errors: Vec::new(),
        }
    }

    fn note(&mut self, ev: &Value) {
        let p = &ev["params"];
        match ev["method"].as_str() {
            Some("Runtime.exceptionThrown") => self
                .errors
                .push(format!("exception: {}", p["exceptionDetails"])),
            Some("Runtime.consoleAPICalled") if p["type"] == "error" => {
                self.errors.push(format!("console.error: {}", p["args"]))
            }
            Some("Log.entryAdded") if p["entry"]["level"] == "error" => self.errors.push(format!(
                "log: {} ({})",
                p["entry"]["text"], p["entry"]["url"]
            )),
            _ => {}
        }
    }

    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next += 1;
        let id = self.next;
        let msg = json!({ "id": id, "method": method, "params": params });
        self.ws
            .send(tungstenite::Message::text(msg.to_string()))
            .unwrap();
        loop {
            let m = self.ws.read().unwrap();
            let tungstenite::Message::Text(t) = m else {
                continue;
            };
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
            self.note(&v);
        }
    }

    /// Evaluates `expr` in the page (awaiting a promise), its value.
    fn eval(&mut self, expr: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expr, "awaitPromise": true, "returnByValue": true }),
        );
        assert!(r.get("exceptionDetails").is_none(), "{expr}: {r}");
        r["result"]["value"].clone()
    }

    fn wait_for(&mut self, expr: &str, limit: Duration) {
        let t = Instant::now();
        while self.eval(expr) != json!(true) {
            assert!(t.elapsed() < limit, "waited {limit:?} for {expr}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn screenshot(&mut self) -> image::RgbaImage {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap();
        image::load_from_memory(&png).unwrap().to_rgba8()
    }

    fn click(&mut self, x: f64, y: f64) {
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({ "type": kind, "x": x, "y": y, "button": "left", "clickCount": 1 }),
            );
        }
    }
}

/// A page element's box in CSS pixels (the screenshots' pixels at scale 1).
#[derive(Clone, Copy, Debug)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

fn rect(cdp: &mut Cdp, id: &str) -> Rect {
    let v = cdp.eval(&format!(
        "(() => {{ const r = document.getElementById('{id}').getBoundingClientRect(); \
         return [r.left, r.top, r.width, r.height]; }})()"
    ));
    let f = |i: usize| v[i].as_f64().unwrap();
    Rect {
        x: f(0),
        y: f(1),
        w: f(2),
        h: f(3),
    }
}

fn pixels(img: &image::RgbaImage, r: Rect) -> Vec<[u8; 3]> {
    let mut v = Vec::new();
    for y in r.y as u32..(r.y + r.h) as u32 {
        for x in r.x as u32..(r.x + r.w) as u32 {
            if x < img.width() && y < img.height() {
                let p = img.get_pixel(x, y).0;
                v.push([p[0], p[1], p[2]]);
            }
        }
    }
    v
}

fn distinct(p: &[[u8; 3]]) -> usize {
    let mut v = p.to_vec();
    v.sort_unstable();
    v.dedup();
    v.len()
}

fn differing(a: &image::RgbaImage, b: &image::RgbaImage, r: Rect) -> usize {
    pixels(a, r)
        .iter()
        .zip(pixels(b, r))
        .filter(|(x, y)| **x != *y)
        .count()
}

/// The office's results (CPU engines), in `dir/results`.
fn office_results(dir: &Path) -> PathBuf {
    let mut project = Project::from_config(crate::outputs::copy_office(dir)).unwrap();
    project.simulation_mut().backend = BackendName::Cpu;
    project.simulation_mut().tracer = Some(BackendName::Cpu);
    project.plan().unwrap().run(&mut Quiet).unwrap();
    dir.join("results")
}

/// The first hour of a day-of-year and hour in a standard year.
fn row(day: usize, hour: usize) -> usize {
    day * 24 + hour
}

/// A headless chromium with the DevTools protocol on a free port.
struct Browser {
    child: Child,
    /// `127.0.0.1:PORT` of its DevTools endpoint.
    port: String,
    _profile: tempfile::TempDir,
}

impl Browser {
    /// Starts chromium, or `None` (with a skip line) when there is none
    /// and `DAYLIGHT_REQUIRE_BROWSER` is not `1`.
    fn launch() -> Option<Browser> {
        let Some(browser) = chromium() else {
            assert!(
                std::env::var("DAYLIGHT_REQUIRE_BROWSER").as_deref() != Ok("1"),
                "DAYLIGHT_REQUIRE_BROWSER=1 and no chromium on PATH (apt-get install chromium)"
            );
            eprintln!("skipped: no chromium on PATH (apt-get install chromium)");
            return None;
        };
        let profile = tempfile::tempdir().unwrap();
        let mut child = Command::new(&browser)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--no-default-browser-check",
                "--hide-scrollbars",
                "--remote-debugging-port=0",
                "--window-size=1500,1100",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Chromium writes its DevTools port into the profile once listening.
        let active = profile.path().join("DevToolsActivePort");
        let t = Instant::now();
        let port = loop {
            if let Some(p) = std::fs::read_to_string(&active)
                .ok()
                .and_then(|t| t.lines().next().map(str::to_string))
                .filter(|p| !p.is_empty())
            {
                break format!("127.0.0.1:{p}");
            }
            assert!(
                t.elapsed() < Duration::from_secs(60),
                "chromium wrote no DevToolsActivePort"
            );
            if let Some(status) = child.try_wait().unwrap() {
                panic!("chromium exited: {status}");
            }
            std::thread::sleep(Duration::from_millis(100));
        };
        Some(Browser {
            child,
            port,
            _profile: profile,
        })
    }

    /// The page target's protocol connection, at `url` once everything is
    /// drawn, and the page's times (ms from navigation) to its first
    /// picture (the plan) and to every picture drawn.
    fn open(&self, url: &str) -> (Cdp, f64, f64) {
        let port = &self.port;
        let mut s = TcpStream::connect(port).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        // Chromium keeps the connection open: read what Content-Length says.
        write!(s, "GET /json/list HTTP/1.1\r\nHost: {port}\r\n\r\n").unwrap();
        let mut raw = Vec::new();
        let mut buf = [0u8; 4096];
        let body = loop {
            let n = s.read(&mut buf).unwrap();
            assert!(n > 0, "DevTools closed the connection");
            raw.extend_from_slice(&buf[..n]);
            let text = String::from_utf8_lossy(&raw).into_owned();
            if let Some((head, body)) = text.split_once("\r\n\r\n") {
                let len: usize = head
                    .lines()
                    .find_map(|l| {
                        let (k, v) = l.split_once(':')?;
                        k.eq_ignore_ascii_case("content-length")
                            .then(|| v.trim().parse().ok())?
                    })
                    .expect("a Content-Length");
                if body.len() >= len {
                    break body.to_string();
                }
            }
        };
        let list: Value = serde_json::from_str(&body).unwrap();
        let ws = list
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["type"] == "page")
            .unwrap()["webSocketDebuggerUrl"]
            .as_str()
            .unwrap()
            .to_string();
        let mut cdp = Cdp::connect(&ws);
        for m in ["Runtime.enable", "Log.enable", "Page.enable"] {
            cdp.call(m, json!({}));
        }
        cdp.call(
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": 1500, "height": 1100, "deviceScaleFactor": 1, "mobile": false }),
        );
        cdp.call("Page.navigate", json!({ "url": url }));
        cdp.wait_for(
            "document.body && document.body.dataset.ready === '1'",
            Duration::from_secs(60),
        );
        let first = cdp.eval("window.firstPicture").as_f64().unwrap();
        let all = cdp.eval("window.allDrawn").as_f64().unwrap();
        (cdp, first, all)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn view_in_a_headless_browser() {
    let Some(browser) = Browser::launch() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let results = office_results(dir.path());
    let v = view(&[results.to_str().unwrap(), "--port", "0"]);
    // 21 March 12:30, the hour of the first image.
    let march = row(31 + 28 + 20, 12);
    let (mut cdp, first, all) = browser.open(&format!("{}#hour={march}", v.url));
    eprintln!(
        "daylight view, office results (140 sensors, 3 images): first picture (the plan) \
         {first:.0} ms after navigation, everything drawn {all:.0} ms"
    );
    // The view's glare, evaluated by the server as evalglare does, follows
    // the picture.
    cdp.wait_for(
        "document.getElementById('view-note').textContent.includes('DGP')",
        Duration::from_secs(30),
    );
    let shot1 = cdp.screenshot();
    let (plan, legend, year, picture) = (
        rect(&mut cdp, "plan"),
        rect(&mut cdp, "legend"),
        rect(&mut cdp, "year"),
        rect(&mut cdp, "picture"),
    );
    // The legend shows the palette (app.js's PALETTE): its ends exactly
    // (dark violet, red), every stop between them within a few levels.
    let lp = pixels(&shot1, legend);
    for c in [[42, 0, 122], [255, 0, 0]] {
        assert!(lp.contains(&c), "legend lacks {c:?}");
    }
    for c in [
        [0u8, 64, 255],
        [0, 192, 200],
        [64, 208, 64],
        [255, 255, 0],
        [255, 128, 0],
    ] {
        let near = |p: &[u8; 3]| (0..3).all(|k| p[k].abs_diff(c[k]) <= 6);
        assert!(lp.iter().any(near), "legend lacks {c:?}");
    }
    // The plan: 140 cells in many colours, most of its box painted.
    let pp = pixels(&shot1, plan);
    let painted = pp.iter().filter(|p| **p != [255, 255, 255]).count();
    assert!(distinct(&pp) > 20, "plan: {} colours", distinct(&pp));
    assert!(
        painted * 5 > pp.len(),
        "plan: {painted} of {} painted",
        pp.len()
    );
    // The temporal map: the year in colour, nights dark.
    let yp = pixels(&shot1, year);
    assert!(distinct(&yp) > 20, "year: {} colours", distinct(&yp));
    assert!(yp.contains(&[40, 40, 48]), "year: no night");
    // The luminance image of 21 March 12:30.
    let note = cdp.eval("document.getElementById('view-note').textContent");
    assert!(
        note.as_str().unwrap().contains("occupant_0321_1230.hdr")
            && note.as_str().unwrap().contains("(the chosen hour)"),
        "{note}"
    );
    assert!(distinct(&pixels(&shot1, picture)) > 10);

    // Click 21 June 9:00 on the temporal map (day 171 from 0, two pixels a
    // day after a 12-pixel axis, four a hour).
    let june = row(31 + 28 + 31 + 30 + 31 + 20, 9);
    cdp.click(year.x + 12.0 + 171.0 * 2.0 + 1.0, year.y + 9.0 * 4.0 + 2.0);
    cdp.wait_for(
        &format!("location.hash.includes('hour={june}&')"),
        Duration::from_secs(20),
    );
    cdp.eval("busy.then(() => true)");
    let shot2 = cdp.screenshot();
    let d = differing(&shot1, &shot2, plan);
    assert!(d > 1000, "the plan changed in {d} pixels only");
    assert_eq!(
        differing(&shot1, &shot2, legend),
        0,
        "the legend is the same scale"
    );
    let note = cdp.eval("document.getElementById('view-note').textContent");
    assert!(
        note.as_str().unwrap().contains("occupant_0621_0930.hdr"),
        "{note}"
    );
    assert!(differing(&shot1, &shot2, picture) > 100);
    // A sensor clicked: its own temporal map.
    cdp.click(plan.x + plan.w / 2.0, plan.y + plan.h / 2.0);
    cdp.wait_for("location.hash.includes('sensor=')", Duration::from_secs(20));
    cdp.eval("busy.then(() => true)");
    let shot3 = cdp.screenshot();
    let sp = pixels(&shot3, rect(&mut cdp, "sensor"));
    assert!(distinct(&sp) > 20, "sensor map: {} colours", distinct(&sp));
    // The page's DA, cDA and UDI (the server's pass over the .ill.mtx,
    // occupancy from the run's notes) against the run's own
    // metrics/desks.csv (daylight_metrics), percent to two decimals.
    let page = cdp.eval(
        "metricValues(0).then(m => [m.da, m.cda, m.udi_below, m.udi_within, m.udi_above].map(a => Array.from(a)))",
    );
    let table = std::fs::read_to_string(results.join("metrics/desks.csv")).unwrap();
    let mut lines = table.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 140);
    for (k, name) in [
        "da_pct",
        "cda_pct",
        "udi_below_pct",
        "udi_within_pct",
        "udi_above_pct",
    ]
    .iter()
    .enumerate()
    {
        let c = head.iter().position(|h| h == name).unwrap();
        for (i, r) in rows.iter().enumerate() {
            let want: f64 = r[c].parse().unwrap();
            let got = 100.0 * page[k][i].as_f64().unwrap();
            assert!(
                (got - want).abs() < 0.006,
                "{name} of sensor {i}: page {got}, run {want}"
            );
        }
    }
    // Live re-thresholding: the plan in DA, then DA at 1000 lux instead
    // of 300: the plan and the year's map change.
    cdp.eval(
        "(() => { const m = document.getElementById('mode'); m.value = 'da'; \
         m.dispatchEvent(new Event('change')); return busy.then(() => true); })()",
    );
    let shot4 = cdp.screenshot();
    cdp.eval(
        "(() => { const e = document.getElementById('da'); e.value = '1000'; \
         e.dispatchEvent(new Event('input')); return true; })()",
    );
    cdp.wait_for("S.da === 1000", Duration::from_secs(20));
    cdp.eval("busy.then(() => true)");
    let shot5 = cdp.screenshot();
    assert!(
        differing(&shot4, &shot5, plan) > 1000,
        "DA at 1000 lux: the plan is the same"
    );
    assert!(
        differing(&shot4, &shot5, year) > 1000,
        "DA at 1000 lux: the year is the same"
    );
    // Export: the PNG of the plan, and the CSV of the data shown (the
    // sensor's year, with a sensor chosen) against the run's desks.ill.csv.
    cdp.eval(
        "(() => { window.download = (name, blob) => { window.got = { name, size: blob.size }; \
         blob.text().then(t => { window.got.text = t; }); }; return true; })()",
    );
    cdp.eval("document.getElementById('png').click(), true");
    cdp.wait_for(
        "!!window.got && window.got.text !== undefined",
        Duration::from_secs(20),
    );
    let got = cdp.eval("window.got");
    assert!(
        got["name"].as_str().unwrap().ends_with(".png"),
        "{}",
        got["name"]
    );
    assert!(got["size"].as_u64().unwrap() > 1000, "{}", got["size"]);
    cdp.eval("window.got = null, document.getElementById('csv').click(), true");
    cdp.wait_for(
        "!!window.got && window.got.text !== undefined",
        Duration::from_secs(20),
    );
    let got = cdp.eval("window.got");
    let sensor: usize = cdp.eval("S.sensor").as_u64().unwrap() as usize;
    assert_eq!(got["name"], format!("desks_sensor{sensor}.csv"));
    let csv = got["text"].as_str().unwrap();
    let run = std::fs::read_to_string(results.join("desks.ill.csv")).unwrap();
    let (mut ours, mut theirs) = (csv.lines(), run.lines());
    assert_eq!(ours.next(), Some("row,month,day,hour,lux"));
    theirs.next();
    let mut n = 0;
    for (a, b) in ours.zip(theirs) {
        let a: Vec<&str> = a.split(',').collect();
        let b: Vec<&str> = b.split(',').collect();
        assert_eq!(a[1..4], b[0..3], "row {n}: month, day, hour");
        let (x, y): (f64, f64) = (a[4].parse().unwrap(), b[3 + sensor].parse().unwrap());
        assert!(
            (x - y).abs() <= 0.05 + 1e-6 * y,
            "row {n}: {x} against the run's {y}"
        );
        n += 1;
    }
    assert_eq!(n, 8760);
    let title = cdp.eval("document.title");
    assert_eq!(title, "daylight view");
    // Events that arrived after the last reply.
    cdp.eval("1");
    assert!(cdp.errors.is_empty(), "{:#?}", cdp.errors);
    if let Some(out) = std::env::var_os("DAYLIGHT_VIEW_SCREENSHOTS") {
        let out = PathBuf::from(out);
        std::fs::create_dir_all(&out).unwrap();
        for (i, s) in [&shot1, &shot2, &shot3].iter().enumerate() {
            s.save(out.join(format!("view-{}.png", i + 1))).unwrap();
        }
    }
    drop(cdp);
    drop(browser);
    let (status, out, _) = v.interrupt();
    assert!(
        status.success() && out.contains("stopped"),
        "{status:?} {out}"
    );
}

/// A synthetic results folder for the timings of issue 18: a grid of
/// `side x side` sensors (0.5 m cells) over a standard year, values from
/// a formula (dark at night), positions and areas in `metrics/big.csv`;
/// and a view of `res x res` pixels with an image at each of the first
/// `images` daylit hours (hard links of one picture: what the index
/// reads is their names, and the page decodes one).
fn synthetic(dir: &Path, side: usize, res: usize, images: usize) {
    let n = side * side;
    let mut f = std::io::BufWriter::new(std::fs::File::create(dir.join("big.ill.mtx")).unwrap());
    write!(
        f,
        "#?RADIANCE\nsynthetic results of tests/viewer.rs\nNROWS=8760\nNCOLS={n}\nNCOMP=1\nBigEndian=0\nFORMAT=float\n\n"
    )
    .unwrap();
    let mut row = vec![0u8; 4 * n];
    let fall: Vec<f32> = (0..n)
        .map(|i| 6000.0 * (-3.0 * (i / side) as f32 / side as f32).exp())
        .collect();
    for h in 0..8760 {
        let hod = h % 24;
        let sun = if (6..19).contains(&hod) {
            (std::f32::consts::PI * (hod as f32 - 5.5) / 13.0).sin()
        } else {
            0.0
        };
        let season = 1.0 + 0.5 * (std::f32::consts::TAU * (h / 24) as f32 / 365.0).cos();
        for (c, f) in row.chunks_exact_mut(4).zip(&fall) {
            c.copy_from_slice(&(sun * season * f).to_le_bytes());
        }
        f.write_all(&row).unwrap();
    }
    f.flush().unwrap();
    std::fs::create_dir_all(dir.join("metrics")).unwrap();
    let mut csv = String::from("sensor,x,y,z,area_m2\n");
    for i in 0..n {
        csv += &format!(
            "{i},{},{},0.8,0.25\n",
            0.5 * (i % side) as f64,
            -0.5 * (i / side) as f64
        );
    }
    std::fs::write(dir.join("metrics/big.csv"), csv).unwrap();
    let view = daylight_scene::view::View::from_args(
        "-vta -vp 3 -1 1.2 -vd 0 1 0 -vu 0 0 1 -vh 180 -vv 180",
    )
    .unwrap();
    let mut img = daylight_metrics::hdr::HdrImage::new(res, res, Some(view));
    for (i, p) in img.pixels.iter_mut().enumerate() {
        let (x, y) = ((i % res) as f32 / res as f32, (i / res) as f32 / res as f32);
        *p = [10.0 * x * y, 5.0 * x, 2.0 * y];
    }
    let days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
    let mut names = Vec::new();
    'year: for (m, &d) in days.iter().enumerate() {
        for day in 1..=d {
            for hod in 6..19 {
                if names.len() == images {
                    break 'year;
                }
                names.push(format!("big_{:02}{day:02}_{hod:02}30.hdr", m + 1));
            }
        }
    }
    let first = dir.join(&names[0]);
    img.write(&first, &[]).unwrap();
    for n in &names[1..] {
        std::fs::hard_link(&first, dir.join(n)).unwrap();
    }
}

#[test]
#[ignore = "slow: writes a 350 MB results folder; the timings of issue 18"]
fn view_of_large_results_in_a_headless_browser() {
    let Some(browser) = Browser::launch() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let t = Instant::now();
    synthetic(dir.path(), 100, 1000, 4380);
    eprintln!(
        "synthetic folder written in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let v = view(&[dir.path().to_str().unwrap(), "--port", "0"]);
    let up = t.elapsed().as_secs_f64() * 1000.0;
    // 1 January 12:30 (the first image's hour is 06:30; this one has one too).
    let (mut cdp, first, all) = browser.open(&format!("{}#hour=12", v.url));
    eprintln!(
        "daylight view, 10,000 sensors x 8760 hours and 4380 images of 1000 x 1000: \
         server up {up:.0} ms, first picture (the plan) {first:.0} ms after navigation, \
         everything drawn (the year's pass over 350 MB included) {all:.0} ms"
    );
    let note = cdp.eval("document.getElementById('view-note').textContent");
    assert!(
        note.as_str().unwrap().contains("big_0101_1230.hdr"),
        "{note}"
    );
    let shot = cdp.screenshot();
    let pp = pixels(&shot, rect(&mut cdp, "plan"));
    assert!(distinct(&pp) > 20, "plan: {} colours", distinct(&pp));
    cdp.eval("1");
    assert!(cdp.errors.is_empty(), "{:#?}", cdp.errors);
    // A sanity bound only; the timings are recorded, not asserted.
    assert!(first < 60_000.0);
    drop(cdp);
    drop(browser);
    let (status, _, _) = v.interrupt();
    assert!(status.success());
}
