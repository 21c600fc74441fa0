//! Scene geometry as triangles, a BVH over them, ray generation (views,
//! sensors, window sampling for the daylight matrix) and the flat,
//! GPU-ready buffers that shaders/bvh_traverse.wgsl walks.
//!
//! Conventions: axes as Radiance (+Z up, +Y north, +X east); rays are f32
//! with an accepted distance range; a triangle is hit from either side.
//! The CPU traversal (obvhs) is the reference; [`gpu::emulate_closest_hit`]
//! walks the same flat buffers the shader walks, with the shader's
//! arithmetic, so the two can be compared hit for hit.

#![warn(missing_docs)]

pub mod bvh;
pub mod gpu;
pub mod klems;
pub mod mesh;
pub mod rays;
pub mod text;
pub mod triangulate;

pub use bvh::{Accel, Hit, Quality, Ray};
pub use mesh::{mesh_scene, mesh_scene_at, Mesh, Tessellation, Triangle, NO_MATERIAL};
