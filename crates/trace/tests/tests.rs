//! Integration tests of daylight-trace: one binary, one module per area.

// Analytic cases: a furnace, one lit patch, a closed white room.
mod analytic;
// V, D and sun coefficients; V.T.D against tracing through the BSDF window.
mod three_phase;
// The GPU tracer against the analytic cases and the CPU (replicate statistics).
mod gpu;
// Radiance's rfluxmtx regression scene (a mirror, a portal cut by antimatter).
mod rfmirror;
// V, D, DC and Cds of the office against rfluxmtx and rcontrib (slow: ignored).
mod radiance;
