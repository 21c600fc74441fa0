//! `daylight view`: a local web page of a results folder, served until Ctrl-C.

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;

use daylight::viewer::{Bound, Viewer};

/// Arguments of `daylight view`.
#[derive(clap::Args)]
pub struct Args {
    /// The results folder (`output.dir` of a run).
    #[arg(value_name = "RESULTS_DIR")]
    dir: PathBuf,

    /// The port (0: any free one; the URL printed names it).
    #[arg(long, default_value_t = 8765)]
    port: u16,

    /// The address to listen on; anything but loopback lets other machines
    /// read the results (a warning says so).
    #[arg(long, value_name = "ADDR", default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    bind: IpAddr,

    /// Opens the page in the system's browser.
    #[arg(long)]
    open: bool,

    /// A second results folder, shown beside the first or as the difference.
    #[arg(long, value_name = "OTHER_DIR")]
    compare: Option<PathBuf>,
}

/// Runs the command: binds, prints the URL, serves until Ctrl-C.
pub fn run(a: Args, out: &mut dyn Write) -> anyhow::Result<()> {
    let viewer = Viewer::open(&a.dir, a.compare.as_deref())?;
    if !a.bind.is_loopback() {
        eprintln!(
            "daylight: warning: listening on {}: other machines on the network can read these results",
            a.bind
        );
    }
    let bound = Bound::bind(viewer, SocketAddr::new(a.bind, a.port))?;
    let url = bound.url();
    let mut printed = Ok(());
    bound.run_until_ctrl_c(|| {
        printed = writeln!(out, "daylight view: {url} (Ctrl-C stops)").and_then(|()| out.flush());
        if a.open {
            open_browser(&url);
        }
    })?;
    printed?;
    writeln!(out, "daylight view: stopped")?;
    Ok(())
}

/// Asks the desktop to open `url`; a failure is a notice, not an error.
fn open_browser(url: &str) {
    let program = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(program).arg(url).spawn() {
        eprintln!("daylight: could not open a browser ({program}: {e}); open {url}");
    }
}
