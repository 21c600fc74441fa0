//! Integration tests of daylight-matrix: one binary, one module per area.

// Property tests of the products: associativity, chains, chain order (`property_*`).
mod property;
// The matrix-reader fuzz corpus, replayed.
mod fuzz_corpus;
