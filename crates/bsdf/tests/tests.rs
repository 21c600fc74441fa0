//! Integration tests of daylight-bsdf; fixtures and how they were made are in
//! tests/fixtures (make_fixtures.py, run against Radiance 6.0a / pyradiance 1.3.1).
#![allow(missing_docs)]

// shared fixture paths and readers
mod common;
// every shipped file parses; malformed files fail with a location
mod parse;
// Klems bases, matrices and T against rmtxop -ff
mod klems;
// values and hemispherical totals against pyradiance, all files
mod radiance;
// importance sampling: chi-square against evaluation, pdf consistency
mod sampling;
// peaks, tensor-to-Klems conversion, energy checks
mod physics;
// flat GPU layout: CPU emulation against the tree walk, WGSL validation
mod flat;
// packed GPU layout with sampling tables: the sampler against the reference
mod packed;
// the cargo-fuzz corpus through the parser
mod fuzz_corpus;
// numerical stability suite of issue 9: grazing, near-specular, NaN (`stability_*`)
mod stability;
// property tests: bounds, totals, reciprocity (`property_*`)
mod property;
