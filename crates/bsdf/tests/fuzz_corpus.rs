//! Runs the kept cargo-fuzz corpus (crates/bsdf/fuzz/corpus/parse) through
//! the parser and the evaluation, as the fuzz target does, on stable Rust.

use daylight_bsdf::{flags, flat::FlatBsdf, Bsdf};
use std::path::PathBuf;

#[test]
fn fuzz_corpus_never_panics() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/parse");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 30, "corpus has {} files", files.len());
    let (mut ok, mut err) = (0, 0);
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        match Bsdf::from_bytes(f, &bytes) {
            Ok(b) => {
                ok += 1;
                for (i, o) in [
                    ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
                    ([0.6, 0.0, 0.8], [0.0, 0.6, 0.8]),
                    ([0.0, 0.6, -0.8], [0.8, 0.0, 0.6]),
                ] {
                    assert!(b.eval(i, o).is_finite(), "{}", f.display());
                    assert!(b.direct_hemi(i, flags::ALL).is_finite());
                    let _ = b.sample(i, [0.3, 0.6, 0.9]);
                }
                let _ = FlatBsdf::new(&b);
            }
            Err(e) => {
                err += 1;
                // every error names the file and a byte offset inside it
                assert_eq!(e.file, *f);
                assert!(e.offset as usize <= bytes.len(), "{e}");
                assert!(!e.to_string().is_empty());
            }
        }
    }
    // the corpus holds both valid and malformed files
    assert!(ok >= 6 && err >= 20, "{ok} parsed, {err} refused");
}
