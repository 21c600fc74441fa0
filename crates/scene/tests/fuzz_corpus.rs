//! Replays the fuzz corpus (fuzz/corpus/parse) through the parser, plus,
//! for the hand-written seeds, every truncation at a word boundary and
//! deterministic byte mutations: each must give a scene or an error, never
//! a panic, and an error must name a line inside the input.

use daylight_scene::{parse_str, ParseOptions};
use std::path::Path;

fn check(text: &str, opts: &ParseOptions) {
    let lines = text.lines().count().max(1);
    let t0 = std::time::Instant::now();
    let r = parse_str(text, Path::new("fuzz.rad"), opts);
    let dt = t0.elapsed().as_secs_f64();
    // A hang guard, not a speed target (benchmarks check speed): only an
    // input that makes the parser all but stop trips it, however loaded
    // the machine running the tests is. The case is kept for replay.
    if dt > 60.0 {
        std::fs::write("/tmp/slow_case.rad", text).unwrap();
        panic!("slow case ({dt} s) written to /tmp/slow_case.rad");
    }
    if let Err(e) = r {
        if let Some(l) = &e.location {
            if l.file.as_ref() == Path::new("fuzz.rad") {
                assert!(l.line >= 1 && l.line <= lines + 1, "{e} (of {lines} lines)");
            }
        }
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn corpus_never_panics() {
    let dir = daylight_testkit::root().join("fuzz/corpus/parse");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 20, "corpus too small: {}", files.len());
    let opts = [
        ParseOptions {
            no_file_access: true,
            ..Default::default()
        },
        ParseOptions {
            allow_unsupported: true,
            no_file_access: true,
            ..Default::default()
        },
    ];
    let mut cases = 0;
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        for o in &opts {
            check(&text, o);
        }
        // Inputs libFuzzer found (named by their hash) are replayed as they
        // are; the hand-written seeds also get truncations and mutations.
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.len() == 40 && name.bytes().all(|b| b.is_ascii_hexdigit()) {
            continue;
        }
        // Every truncation at a white-space boundary (at most 400 per file).
        let cuts: Vec<usize> = text
            .char_indices()
            .filter(|(_, c)| c.is_whitespace())
            .map(|(i, _)| i)
            .collect();
        let step = (cuts.len() / 400).max(1);
        for &i in cuts.iter().step_by(step) {
            check(&text[..i], &opts[0]);
            cases += 1;
        }
        // Deterministic byte mutations.
        let mut x: u64 = 0x2545_F491_4F6C_DD1D ^ bytes.len() as u64;
        for _ in 0..200 {
            if bytes.is_empty() {
                break;
            }
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mut b = bytes.clone();
            let pos = (x as usize) % b.len();
            b[pos] = match (x >> 32) % 6 {
                0 => b'"',
                1 => b'!',
                2 => b'#',
                3 => b'\n',
                4 => b'-',
                _ => (x >> 40) as u8,
            };
            check(&String::from_utf8_lossy(&b), &opts[(x >> 50) as usize % 2]);
            cases += 1;
        }
    }
    assert!(cases > 1000);
}
