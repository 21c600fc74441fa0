//! Fuzzes the Radiance scene parser: any input must give a scene or an
//! error, never a panic, and never open a file.
//!
//! Run with `cargo +nightly fuzz run parse fuzz/corpus/parse` from the
//! repository root; the corpus is kept in fuzz/corpus/parse and replayed by
//! crates/scene/tests/fuzz_corpus.rs on stable in every test run.

#![no_main]

use daylight_scene::{parse_str, ParseOptions};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let opts = ParseOptions {
        allow_unsupported: data.first().is_some_and(|b| b & 1 == 1),
        no_file_access: true,
        ..ParseOptions::default()
    };
    let _ = parse_str(&text, Path::new("fuzz.rad"), &opts);
});
