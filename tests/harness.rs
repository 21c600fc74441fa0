//! A tiny harness: the built binary run in a temp dir, and its outputs
//! read (fixtures and the example projects: daylight-testkit).

use std::path::Path;
use std::process::Output;

/// Runs `daylight args...` in `dir`.
pub fn daylight(dir: &Path, args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_daylight"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the daylight binary runs")
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The data tokens of an ascii matrix file (everything after the header).
pub fn data_tokens(text: &str) -> Vec<String> {
    let body = text.split_once("\n\n").map_or("", |(_, b)| b);
    body.split_ascii_whitespace().map(str::to_string).collect()
}

/// Files in `dir` (names), sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
