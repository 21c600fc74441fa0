//! Replays the matrix-reader fuzz corpus (fuzz/corpus/matrix, fuzz
//! target `matrix`) on stable: any bytes give a matrix or an error, never
//! a panic or an allocation the input cannot back.

use daylight_matrix::io::read_from;

#[test]
fn matrix_corpus_never_panics() {
    let n = daylight_testkit::replay_corpus("matrix", |bytes| match read_from(bytes) {
        Ok((m, _)) => assert!(m.data().iter().all(|v| v.is_finite())),
        Err(e) => assert!(!e.to_string().is_empty()),
    });
    assert!(n > 1000, "{n}");
}
