//! Commands that write to standard output survive a reader that goes away
//! (`daylight bsdf info X | head -1`): they end with success and print
//! nothing to standard error, whether the pipe closes before the first
//! write or after the first line.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root(rel: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    p.to_string_lossy().into_owned()
}

/// The commands: small outputs and large ones (many pipe buffers).
fn commands() -> Vec<Vec<String>> {
    let s = |v: &[&str]| v.iter().map(|w| w.to_string()).collect::<Vec<_>>();
    vec![
        s(&["bsdf", "info", &root("scenes/office/blinds30.xml")]),
        s(&["sky", &root("crates/sky/tests/fixtures/test.wea")]),
        s(&[
            "sky",
            "-m",
            "4",
            &root("crates/sky/tests/fixtures/test.wea"),
        ]),
        s(&["scene", "info", &root("scenes/plain-room/room.rad")]),
        s(&[
            "scene",
            "rays",
            "view",
            "--vf",
            &root("scenes/plain-room/view.vf"),
            "-x",
            "256",
            "-y",
            "256",
        ]),
        s(&[
            "timestep",
            &root("tests/fixtures/radiance/dc.mtx"),
            &root("tests/fixtures/radiance/sky.smx"),
            "--backend",
            "cpu",
        ]),
    ]
}

/// Runs `args`, reading `lines` lines of its output before closing the
/// pipe, and returns its exit status and standard error.
fn run_closing_after(args: &[String], lines: usize) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the daylight binary runs");
    {
        let mut out = BufReader::new(child.stdout.take().expect("piped"));
        let mut line = String::new();
        for _ in 0..lines {
            line.clear();
            out.read_line(&mut line).expect("a line of output");
        }
        // Dropped here: the read end closes.
    }
    let out = child.wait_with_output().expect("the command ends");
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_pipe_ends_commands_quietly_with_success() {
    for args in commands() {
        for lines in [0, 1] {
            let (status, err) = run_closing_after(&args, lines);
            // The inputs' own warnings (the test weather is three days, not
            // a year) are not about the pipe: everything else is.
            let err: String = err.lines().filter(|l| !l.contains("warning:")).collect();
            assert!(
                status.success(),
                "{args:?} (pipe closed after {lines} lines): {status}: {err}"
            );
            assert!(
                err.is_empty(),
                "{args:?} (pipe closed after {lines} lines) wrote to stderr: {err}"
            );
        }
    }
}
