//! The HTTP side: the routes of the page and the data (see the crate's
//! table), the checks every request goes through (GET only, the `Host`
//! header, paths inside the folder), and the server's life: bound to an
//! address, run until a shutdown future completes (Ctrl-C in the binary),
//! finishing the requests in flight (graceful shutdown).

use std::collections::HashMap;
use std::future::Future;
use std::net::SocketAddr;
use std::path::{Component, Path as FsPath, PathBuf};
use std::sync::{Arc, Mutex};

use axum::body::Body;
use axum::extract::{Path, Query, Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;

use crate::data::luminance;
use crate::folder::Folder;
use crate::ViewerError;

/// The page, embedded.
const INDEX_HTML: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const APP_CSS: &str = include_str!("page/app.css");

/// Files larger than this are not sent whole by `/files/`: the matrices
/// are read through the data routes.
const FILE_LIMIT: u64 = 64 << 20;

/// Arrays kept per folder before the cache starts over.
const CACHE_ENTRIES: usize = 64;

/// The page's own resources only: nothing from another origin.
const CSP: &str = "default-src 'self'; img-src 'self' blob: data:; object-src 'none'; \
                   base-uri 'none'; frame-ancestors 'none'";

/// A computed array's key: the grid, the direct sun or not, and the bits
/// of the thresholds it was computed for.
type Key = (usize, bool, [u32; 3]);

/// One folder and the arrays computed from it so far.
struct Side {
    folder: Folder,
    /// The bytes sent for each key.
    cache: Mutex<HashMap<Key, Arc<Vec<u8>>>>,
    /// The glare of each image evaluated so far (JSON).
    glare: Mutex<HashMap<String, Arc<Vec<u8>>>>,
}

impl Side {
    fn cached(
        &self,
        key: Key,
        make: impl FnOnce() -> Result<Vec<u8>, ViewerError>,
    ) -> Result<Arc<Vec<u8>>, ViewerError> {
        if let Some(b) = self.cache.lock().expect("not poisoned").get(&key) {
            return Ok(b.clone());
        }
        let b = Arc::new(make()?);
        let mut c = self.cache.lock().expect("not poisoned");
        if c.len() >= CACHE_ENTRIES {
            c.clear();
        }
        c.insert(key, b.clone());
        Ok(b)
    }
}

/// The folders a viewer serves: the one viewed and, optionally, one to
/// compare it with.
pub struct Viewer {
    sides: Vec<Side>,
    index: Vec<u8>,
}

impl Viewer {
    /// Reads the folder `dir` (and `compare`) as [`Folder::open`] does.
    pub fn open(dir: &FsPath, compare: Option<&FsPath>) -> Result<Viewer, ViewerError> {
        let mut folders = vec![Folder::open(dir)?];
        if let Some(c) = compare {
            folders.push(Folder::open(c)?);
        }
        // Serialised directly (not through a JSON value) so that f32
        // numbers keep their shortest form.
        #[derive(serde::Serialize)]
        struct Index<'a> {
            sides: &'a [Folder],
        }
        let index = serde_json::to_vec(&Index { sides: &folders }).expect("plain data serialises");
        Ok(Viewer {
            sides: folders
                .into_iter()
                .map(|folder| Side {
                    folder,
                    cache: Mutex::new(HashMap::new()),
                    glare: Mutex::new(HashMap::new()),
                })
                .collect(),
            index,
        })
    }

    /// The folders, the viewed one first.
    pub fn folders(&self) -> impl Iterator<Item = &Folder> {
        self.sides.iter().map(|s| &s.folder)
    }
}

struct App {
    viewer: Viewer,
    /// `Host` values answered; empty: any (bound to every interface).
    hosts: Vec<String>,
}

/// Headers every answer carries.
fn secured(mut r: Response) -> Response {
    let h = r.headers_mut();
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CSP),
    );
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    r
}

async fn checks(State(app): State<Arc<App>>, req: Request, next: Next) -> Response {
    let host_ok = app.hosts.is_empty()
        || req
            .headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .is_some_and(|h| app.hosts.iter().any(|a| a.eq_ignore_ascii_case(h)));
    if !host_ok {
        return secured((StatusCode::FORBIDDEN, "unexpected Host\n").into_response());
    }
    secured(next.run(req).await)
}

fn text(status: StatusCode, body: String) -> Response {
    (
        status,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        body,
    )
        .into_response()
}

fn error(e: ViewerError) -> Response {
    match e {
        ViewerError::NotFound(m) => text(StatusCode::NOT_FOUND, format!("not found: {m}\n")),
        e => text(StatusCode::INTERNAL_SERVER_ERROR, format!("{e}\n")),
    }
}

fn binary(bytes: Arc<Vec<u8>>) -> Response {
    (
        [(header::CONTENT_TYPE, "application/octet-stream")],
        Body::from(bytes.as_ref().clone()),
    )
        .into_response()
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn side(app: &App, i: usize) -> Result<&Side, ViewerError> {
    app.viewer
        .sides
        .get(i)
        .ok_or_else(|| ViewerError::NotFound(format!("folder {i}")))
}

/// Runs `f` on the blocking pool (file reads) and answers its bytes.
async fn blocking(
    app: Arc<App>,
    f: impl FnOnce(&App) -> Result<Arc<Vec<u8>>, ViewerError> + Send + 'static,
) -> Response {
    match tokio::task::spawn_blocking(move || f(&app)).await {
        Ok(Ok(b)) => binary(b),
        Ok(Err(e)) => error(e),
        Err(e) => text(StatusCode::INTERNAL_SERVER_ERROR, format!("{e}\n")),
    }
}

fn grid_index(s: &Side, name: &str) -> Result<usize, ViewerError> {
    s.folder
        .grids
        .iter()
        .position(|g| g.name == name)
        .ok_or_else(|| ViewerError::NotFound(format!("grid {name}")))
}

fn wants_direct(q: &HashMap<String, String>) -> bool {
    q.get("direct").is_some_and(|v| v == "1")
}

fn matrix(s: &Side, g: usize, direct: bool) -> Result<&crate::MatrixFile, ViewerError> {
    let grid = &s.folder.grids[g];
    if direct {
        grid.direct_file
            .as_ref()
            .ok_or_else(|| ViewerError::NotFound(format!("the direct sun of grid {}", grid.name)))
    } else {
        Ok(&grid.total)
    }
}

fn number(q: &HashMap<String, String>, key: &str, default: f32) -> Result<f32, ViewerError> {
    match q.get(key) {
        None => Ok(default),
        Some(v) => v
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| ViewerError::NotFound(format!("{key}={v} is not a number"))),
    }
}

async fn hour(
    State(app): State<Arc<App>>,
    Path((si, grid, row)): Path<(usize, String, usize)>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    blocking(app, move |app| {
        let s = side(app, si)?;
        let g = grid_index(s, &grid)?;
        Ok(Arc::new(f32_bytes(
            &matrix(s, g, wants_direct(&q))?.row(row)?,
        )))
    })
    .await
}

async fn sensor(
    State(app): State<Arc<App>>,
    Path((si, grid, col)): Path<(usize, String, usize)>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    blocking(app, move |app| {
        let s = side(app, si)?;
        let g = grid_index(s, &grid)?;
        Ok(Arc::new(f32_bytes(
            &matrix(s, g, wants_direct(&q))?.column(col)?,
        )))
    })
    .await
}

async fn share(
    State(app): State<Arc<App>>,
    Path((si, grid)): Path<(usize, String)>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    blocking(app, move |app| {
        let s = side(app, si)?;
        let g = grid_index(s, &grid)?;
        let lux = number(&q, "lux", s.folder.thresholds.da)?;
        let direct = wants_direct(&q);
        s.cached((g, direct, [lux.to_bits(), 0, 0]), || {
            let m = matrix(s, g, direct)?;
            let (share, max) = m.share_above(lux, s.folder.grids[g].areas.as_deref())?;
            let mut b = f32_bytes(&share);
            b.extend(f32_bytes(&max));
            Ok(b)
        })
    })
    .await
}

async fn metrics(
    State(app): State<Arc<App>>,
    Path((si, grid)): Path<(usize, String)>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    blocking(app, move |app| {
        let s = side(app, si)?;
        let g = grid_index(s, &grid)?;
        let t = s.folder.thresholds;
        let da = number(&q, "da", t.da)?;
        let low = number(&q, "low", t.udi_low)?;
        let high = number(&q, "high", t.udi_high)?;
        let key = [da.to_bits(), low.to_bits(), high.to_bits()];
        // `false` in the key: the totals' metrics (shares use the flag for
        // the direct sun, which metrics never read).
        s.cached((g, false, key), || {
            let occupied: Option<Vec<bool>> = s
                .folder
                .hours
                .occupied
                .as_ref()
                .map(|o| o.iter().map(|&f| f == 1).collect());
            Ok(f32_bytes(&s.folder.grids[g].total.sensor_metrics(
                occupied.as_deref(),
                da,
                low,
                high,
            )?))
        })
    })
    .await
}

async fn image(State(app): State<Arc<App>>, Path((si, file)): Path<(usize, String)>) -> Response {
    blocking(app, move |app| {
        let s = side(app, si)?;
        // Only the images the index lists: a name, never a path.
        if s.folder.image(&file).is_none() {
            return Err(ViewerError::NotFound(format!("image {file}")));
        }
        let l = luminance(&s.folder.root().join(&file))?;
        let mut b = Vec::with_capacity(8 + 4 * l.values.len());
        b.extend((l.width as u32).to_le_bytes());
        b.extend((l.height as u32).to_le_bytes());
        b.extend(f32_bytes(&l.values));
        Ok(Arc::new(b))
    })
    .await
}

/// The glare of an image as evalglare evaluates it (daylight_metrics'
/// defaults: sources above 2000 cd/m2, the view from the image's header):
/// JSON `{dgp, ev, sources: [{x, y, pixels, luminance, omega}]}`, `x`
/// and `y` the centroid in pixels from the left and the top.
async fn glare(State(app): State<Arc<App>>, Path((si, file)): Path<(usize, String)>) -> Response {
    let r = tokio::task::spawn_blocking(move || -> Result<Arc<Vec<u8>>, ViewerError> {
        let s = side(&app, si)?;
        if s.folder.image(&file).is_none() {
            return Err(ViewerError::NotFound(format!("image {file}")));
        }
        if let Some(b) = s.glare.lock().expect("not poisoned").get(&file) {
            return Ok(b.clone());
        }
        let path = s.folder.root().join(&file);
        let bad = |e: daylight_metrics::MetricsError| ViewerError::Format {
            path: path.clone(),
            message: e.to_string(),
        };
        let img = daylight_metrics::hdr::HdrImage::read(&path).map_err(bad)?;
        let g = daylight_metrics::glare::evaluate_image(
            &img,
            None,
            &daylight_metrics::glare::GlareOptions::default(),
        )
        .map_err(bad)?;
        let json = serde_json::json!({
            "dgp": g.dgp,
            "ev": g.ev,
            "sources": g.sources.iter().map(|s| serde_json::json!({
                "x": s.x, "y": s.y, "pixels": s.pixels,
                "luminance": s.luminance, "omega": s.omega,
            })).collect::<Vec<_>>(),
        });
        let b = Arc::new(serde_json::to_vec(&json).expect("plain data serialises"));
        let mut c = s.glare.lock().expect("not poisoned");
        if c.len() >= CACHE_ENTRIES {
            c.clear();
        }
        c.insert(file, b.clone());
        Ok(b)
    })
    .await;
    match r {
        Ok(Ok(b)) => (
            [(header::CONTENT_TYPE, "application/json")],
            Body::from(b.as_ref().clone()),
        )
            .into_response(),
        Ok(Err(e)) => error(e),
        Err(e) => text(StatusCode::INTERNAL_SERVER_ERROR, format!("{e}\n")),
    }
}

/// `rel` (as decoded from the request) inside `root`, or the status that
/// refuses it: 404 for a path that is not plainly relative (`..`, a root,
/// a drive, a dot file) or names nothing, 403 for one whose real path
/// (symbolic links followed) is outside the folder.
pub(crate) fn inside(root: &FsPath, rel: &str) -> Result<PathBuf, StatusCode> {
    if rel.is_empty() || rel.contains('\\') || rel.contains('\0') {
        return Err(StatusCode::NOT_FOUND);
    }
    let p = FsPath::new(rel);
    for c in p.components() {
        match c {
            Component::Normal(n) if !n.to_string_lossy().starts_with('.') => {}
            _ => return Err(StatusCode::NOT_FOUND),
        }
    }
    let real = root
        .join(p)
        .canonicalize()
        .map_err(|_| StatusCode::NOT_FOUND)?;
    if !real.starts_with(root) {
        return Err(StatusCode::FORBIDDEN);
    }
    if !real.is_file() {
        return Err(StatusCode::NOT_FOUND);
    }
    Ok(real)
}

async fn file(State(app): State<Arc<App>>, Path((si, rel)): Path<(usize, String)>) -> Response {
    let Ok(s) = side(&app, si) else {
        return text(StatusCode::NOT_FOUND, "no such folder\n".into());
    };
    let path = match inside(s.folder.root(), &rel) {
        Ok(p) => p,
        Err(status) => {
            return text(
                status,
                format!("{}\n", status.canonical_reason().unwrap_or("")),
            )
        }
    };
    let kind = match path.extension().and_then(|e| e.to_str()) {
        Some("csv" | "txt") => "text/plain; charset=utf-8",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("html") => "text/html; charset=utf-8",
        _ => "application/octet-stream",
    };
    let read = tokio::task::spawn_blocking(move || {
        let len = std::fs::metadata(&path)?.len();
        if len > FILE_LIMIT {
            return Ok(Err(len));
        }
        std::fs::read(&path).map(Ok)
    })
    .await;
    match read {
        Ok(Ok(Ok(b))) => ([(header::CONTENT_TYPE, kind)], b).into_response(),
        Ok(Ok(Err(len))) => text(
            StatusCode::PAYLOAD_TOO_LARGE,
            format!("{rel}: {len} bytes; matrices are read through /api/\n"),
        ),
        Ok(Err(e)) => text(StatusCode::INTERNAL_SERVER_ERROR, format!("{e}\n")),
        Err(e) => text(StatusCode::INTERNAL_SERVER_ERROR, format!("{e}\n")),
    }
}

fn page(kind: &'static str, body: &'static str) -> Response {
    ([(header::CONTENT_TYPE, kind)], body).into_response()
}

fn router(app: Arc<App>) -> Router {
    Router::new()
        .route(
            "/",
            get(|| async { page("text/html; charset=utf-8", INDEX_HTML) }),
        )
        .route(
            "/app.js",
            get(|| async { page("text/javascript; charset=utf-8", APP_JS) }),
        )
        .route(
            "/app.css",
            get(|| async { page("text/css; charset=utf-8", APP_CSS) }),
        )
        .route(
            "/api/index",
            get(|State(app): State<Arc<App>>| async move {
                (
                    [(header::CONTENT_TYPE, "application/json")],
                    app.viewer.index.clone(),
                )
                    .into_response()
            }),
        )
        .route("/api/{side}/grid/{grid}/hour/{row}", get(hour))
        .route("/api/{side}/grid/{grid}/sensor/{col}", get(sensor))
        .route("/api/{side}/grid/{grid}/share", get(share))
        .route("/api/{side}/grid/{grid}/metrics", get(metrics))
        .route("/api/{side}/image/{file}", get(image))
        .route("/api/{side}/glare/{file}", get(glare))
        .route("/files/{side}/{*path}", get(file))
        .fallback(|| async { text(StatusCode::NOT_FOUND, "not found\n".into()) })
        .layer(middleware::from_fn_with_state(app.clone(), checks))
        .with_state(app)
}

/// A viewer bound to an address, not yet serving.
pub struct Bound {
    runtime: tokio::runtime::Runtime,
    listener: tokio::net::TcpListener,
    app: Arc<App>,
    addr: SocketAddr,
}

impl Bound {
    /// Binds `addr` (port 0: any free port) for `viewer`.
    pub fn bind(viewer: Viewer, addr: SocketAddr) -> Result<Bound, ViewerError> {
        let err = |source| ViewerError::Server {
            addr: addr.to_string(),
            source,
        };
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(err)?;
        let std = std::net::TcpListener::bind(addr).map_err(err)?;
        std.set_nonblocking(true).map_err(err)?;
        let addr = std.local_addr().map_err(err)?;
        let listener = {
            let _guard = runtime.enter();
            tokio::net::TcpListener::from_std(std).map_err(err)?
        };
        let port = addr.port();
        let hosts = if addr.ip().is_unspecified() {
            Vec::new()
        } else {
            let mut h = vec![addr.to_string()];
            if addr.ip().is_loopback() {
                h.push(format!("localhost:{port}"));
            }
            h
        };
        Ok(Bound {
            runtime,
            listener,
            app: Arc::new(App { viewer, hosts }),
            addr,
        })
    }

    /// The address bound (its port when 0 was asked for).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Serves until `shutdown` completes, then finishes the requests in
    /// flight and returns.
    pub fn run(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> Result<(), ViewerError> {
        let Bound {
            runtime,
            listener,
            app,
            addr,
        } = self;
        runtime
            .block_on(async move {
                axum::serve(listener, router(app))
                    .with_graceful_shutdown(shutdown)
                    .await
            })
            .map_err(|source| ViewerError::Server {
                addr: addr.to_string(),
                source,
            })
    }

    /// Serves until Ctrl-C (SIGINT), calling `ready` once the handler of
    /// the signal is in place (so that a Ctrl-C right after the URL is
    /// printed still stops the server gracefully).
    pub fn run_until_ctrl_c(self, ready: impl FnOnce()) -> Result<(), ViewerError> {
        let err = |source| ViewerError::Server {
            addr: self.addr.to_string(),
            source,
        };
        #[cfg(unix)]
        let stop = {
            use tokio::signal::unix::{signal, SignalKind};
            let mut s = {
                let _guard = self.runtime.enter();
                signal(SignalKind::interrupt()).map_err(err)?
            };
            async move {
                s.recv().await;
            }
        };
        #[cfg(not(unix))]
        let stop = {
            let _ = err;
            async {
                // An error installing the handler leaves only a kill to stop.
                if tokio::signal::ctrl_c().await.is_err() {
                    std::future::pending::<()>().await;
                }
            }
        };
        ready();
        self.run(stop)
    }

    /// Serves on a thread of its own until [`Running::stop`] (or drop).
    pub fn spawn(self) -> Running {
        let addr = self.addr;
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let thread = std::thread::spawn(move || {
            self.run(async {
                let _ = rx.await;
            })
        });
        Running {
            addr,
            stop: Some(tx),
            thread: Some(thread),
        }
    }
}

/// A viewer serving on its own thread.
pub struct Running {
    addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<Result<(), ViewerError>>>,
}

impl Running {
    /// The address it serves on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Shuts the server down gracefully and waits for it.
    pub fn stop(mut self) -> Result<(), ViewerError> {
        self.finish()
    }

    fn finish(&mut self) -> Result<(), ViewerError> {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        match self.thread.take().map(std::thread::JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(ViewerError::Server {
                addr: self.addr.to_string(),
                source: std::io::Error::other("the server thread panicked"),
            }),
            None => Ok(()),
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
