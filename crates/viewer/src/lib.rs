//! `daylight view`: a local web viewer of a results folder.
//!
//! A small HTTP server (axum on tokio) serves one page (HTML, JS and CSS
//! embedded in the binary: no network, no CDN, no build step) and the
//! data it draws, read lazily from the results folder:
//!
//! | request | answer |
//! |---|---|
//! | `GET /` , `/app.js`, `/app.css` | the page |
//! | `GET /api/index` | JSON: each folder's grids (sensor positions, areas, the run's per-sensor metrics), hours (month, day, hour, occupied), views and their images' hours, shading states, glare tables, `metrics/summary.json` |
//! | `GET /api/{side}/grid/{grid}/hour/{row}` | one hour of a grid: sensors x f32 (lux, little-endian); `?direct=1` the direct sun alone |
//! | `GET /api/{side}/grid/{grid}/sensor/{i}` | one sensor's year: rows x f32 |
//! | `GET /api/{side}/grid/{grid}/share?lux=L` | per row the share of the grid (by area) at or above `L`, then per row the largest value: 2 x rows f32, computed in one pass and kept |
//! | `GET /api/{side}/grid/{grid}/metrics?da=&low=&high=` | per sensor DA, cDA, UDI below / within / above over the occupied rows (else the lit ones): 5 x sensors f32, one pass, kept |
//! | `GET /api/{side}/image/{file}` | a view's image as luminance: u32 width, u32 height, then cd/m2 f32 from the top scanline |
//! | `GET /api/{side}/glare/{file}` | the image's glare as evalglare evaluates it (daylight_metrics' defaults, the view from its header): JSON DGP, Ev and the sources' centroids (pixels from the top left), sizes, luminances and solid angles; kept |
//! | `GET /files/{side}/{path}` | a file of the folder as it is (CSV, report), never outside it |
//!
//! `side` is 0 for the folder viewed and 1 for the one it is compared with.
//! The server is read-only (GET only), answers only for files inside the
//! folders (a path with `..`, or whose real path leaves the folder through
//! a symbolic link, is 404 or 403), sends no CORS header (so no other
//! origin reads its answers) and answers only requests whose `Host` is the
//! address it was bound to (a page of another site that rebinds its name
//! to 127.0.0.1 gets 403). Memory stays bounded: a matrix is read a row
//! (or a buffered band of rows) at a time, and what is kept are per-row
//! or per-sensor arrays.

mod data;
mod folder;
mod server;

use std::path::{Path, PathBuf};

pub use data::{luminance, Luminance, MatrixFile};
pub use folder::{Folder, Glare, Grid, Hours, Image, States, Thresholds, ViewImages};
pub use server::{Bound, Running, Viewer};

/// What can go wrong while viewing a results folder.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// A file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A file is not what its name says.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// No such grid, row, sensor or image.
    #[error("not found: {0}")]
    NotFound(String),
    /// The server could not listen or stopped with an error.
    #[error("server on {addr}: {source}")]
    Server {
        /// The address.
        addr: String,
        /// Why.
        source: std::io::Error,
    },
}

impl ViewerError {
    /// A closure making an I/O error of `path`.
    pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> ViewerError + '_ {
        move |source| ViewerError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
