//! Integration tests of daylight-accel: one binary, one module per area.

// First hits against Radiance's rtrace on five scenes (fixtures/rtrace).
mod rtrace;
// The BVH against brute force, the WGSL kernel's CPU emulation, naga validation.
mod traverse;
