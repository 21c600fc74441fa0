//! Fuzz the WINDOW XML parser and the evaluation of whatever it accepts:
//! `cargo +nightly fuzz run parse corpus/parse` from crates/bsdf/fuzz.
//! Any input must give a BSDF or an error, never a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(b) = daylight_bsdf::Bsdf::from_bytes("fuzz.xml", data) {
        for (i, o) in [
            ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
            ([0.6, 0.0, 0.8], [0.0, 0.6, 0.8]),
            ([0.0, 0.6, -0.8], [0.8, 0.0, 0.6]),
        ] {
            let _ = b.eval(i, o);
            let _ = b.direct_hemi(i, daylight_bsdf::flags::ALL);
            let _ = b.sample(i, [0.3, 0.6, 0.9]);
        }
        let _ = daylight_bsdf::flat::FlatBsdf::new(&b);
    }
});
