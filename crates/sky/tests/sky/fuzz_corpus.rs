//! Replays the weather fuzz corpus (fuzz/corpus/weather, fuzz target
//! `weather`) on stable: every input gives weather or an error, never a
//! panic, and the numbers read are finite.

use daylight_sky::weather::parse;

#[test]
fn weather_corpus_never_panics() {
    let n = daylight_testkit::replay_corpus("weather", |bytes| {
        let text = String::from_utf8_lossy(bytes);
        match parse(&text, None) {
            Ok(w) => {
                for r in &w.records {
                    assert!(r.direct.is_finite() && r.diffuse.is_finite(), "{r:?}");
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    });
    assert!(n > 1000, "{n}");
}
