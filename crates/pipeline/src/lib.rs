//! The project pipeline of daylight: a config file read and checked
//! ([`project::config`]), resolved into a plan of content-addressed work
//! units ([`project::Plan`]), and run from the cache or computed
//! ([`project::Plan::run`]); the library entry points of the `daylight
//! matrix` subcommands ([`matrices`]); the one place that picks the GPU
//! or CPU engines ([`backend`]); images out ([`images`]); files written
//! whole or not at all ([`files`]); and the
//! products' benchmark harness ([`bench`]).
//!
//! Most callers reach it through the `daylight` facade crate.

pub mod backend;
pub mod bench;
pub mod files;
pub mod images;
pub mod matrices;
pub mod project;

pub use project::Project;
