//! Fuzzes the weather readers (EPW, .wea, TMY3, chosen by content): any
//! text gives weather or an error, never a panic; weather read is
//! finite where it is numbers.
//!
//! Run with `cargo +nightly fuzz run weather fuzz/corpus/weather`; the
//! corpus is replayed by crates/sky/tests/fuzz_corpus.rs.

#![no_main]

use daylight_sky::weather::parse;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(w) = parse(&text, None) {
        for r in &w.records {
            assert!(r.direct.is_finite() && r.diffuse.is_finite(), "{r:?}");
        }
    }
});
