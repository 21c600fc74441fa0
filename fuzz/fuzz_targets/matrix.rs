//! Fuzzes the Radiance matrix reader (ascii, float, double, RGBE; with
//! or without a header): any bytes give a matrix or an error, never a
//! panic or an allocation the input's length cannot back.
//!
//! Run with `cargo +nightly fuzz run matrix fuzz/corpus/matrix -- -rss_limit_mb=2048`;
//! the corpus is replayed by crates/matrix/tests/fuzz_corpus.rs.

#![no_main]

use daylight_matrix::io::read_from;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((m, _)) = read_from(data) {
        assert!(m.data().iter().all(|v| v.is_finite()));
    }
});
