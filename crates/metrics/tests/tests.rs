//! Integration tests of daylight-metrics: one binary, one module per area.

// Annual glare from products against pictures evaluated one by one, CPU and GPU.
mod annual;
// Glare evaluation against evalglare 3.06: its test image and the office renderings.
mod evalglare;
// The pictures decoded again: size, legend and colours against the scale.
mod pictures;
