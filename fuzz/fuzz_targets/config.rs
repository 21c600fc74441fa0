//! Fuzzes the project configuration: any TOML text must give a project
//! or an error naming the file, and a project's value checks must give
//! Ok or an error, never a panic. No file is read (the check stage reads
//! none).
//!
//! Run with `cargo +nightly fuzz run config fuzz/corpus/config`; the
//! corpus is replayed by crates/pipeline/tests/fuzz_corpus.rs.

#![no_main]

use daylight_pipeline::Project;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Project::from_toml(text, "fuzz/daylight.toml") {
        Ok(p) => {
            if let Err(e) = p.check() {
                assert!(e.to_string().contains("daylight.toml"), "{e}");
            }
        }
        Err(e) => assert!(e.to_string().contains("daylight.toml"), "{e}"),
    }
});
