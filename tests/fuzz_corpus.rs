//! Replays the configuration fuzz corpus (fuzz/corpus/config, fuzz
//! target `config`) on stable: any text gives a project or an error
//! naming the file, and the value checks give Ok or such an error, never
//! a panic.

use daylight::project::Project;

#[test]
fn config_corpus_never_panics() {
    let n = daylight_testkit::replay_corpus("config", |bytes| {
        let Ok(text) = std::str::from_utf8(bytes) else {
            return;
        };
        let r = Project::from_toml(text, "fuzz/daylight.toml").and_then(|p| p.check());
        if let Err(e) = r {
            assert!(e.to_string().contains("daylight.toml"), "{e}");
        }
    });
    assert!(n > 1000, "{n}");
}
