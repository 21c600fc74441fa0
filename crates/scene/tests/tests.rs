//! Integration tests of daylight-scene: one binary, one module per area.

// Parsing against Radiance's xform, the rfluxmtx scene and malformed inputs.
mod parse;
// View rays against the real vwrays for every view type.
mod views;
// OBJ meshes and the OBJ-material to Radiance-modifier map.
mod obj;
// The fuzz corpus, truncations and mutations: a scene or an error, never a panic.
mod fuzz_corpus;
// Files named in scene files, found as Radiance finds them (RAYPATH, current, own folder).
mod search_path;
