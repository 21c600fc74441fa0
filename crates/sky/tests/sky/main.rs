//! Integration tests of the sky crate (one test binary, one module per concern).

// Shared helpers: fixtures, matrix rendering and token comparison.
mod common;
// Our output against gendaymtx 6.0a and the golden test.smx.
mod gendaymtx;
// Hard cases: horizon, night sun, zero years, polar, zenith, leap years.
mod hard_cases;
// Hemispherical integral of the diffuse sky vs the weather's diffuse.
mod integral;
// One moment's sky against gensky and gendaylit 6.0a and rtrace.
mod moment;
// Property tests: the sun's energy and the ground (`property_*`).
mod property;
// Numerical stability suite of issue 9 (`stability_*`).
mod stability;
// Weather readers: formats, errors with locations, warnings with counts.
mod readers;
// The weather fuzz corpus, replayed.
mod fuzz_corpus;
