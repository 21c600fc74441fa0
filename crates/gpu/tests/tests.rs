//! Integration tests of daylight-gpu: one binary, one module per area.

// Every WGSL source parses and validates with naga (no GPU needed).
mod shaders;
