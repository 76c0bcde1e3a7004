//! The library behind `cargo xtask` (the binary in `main.rs` parses the command line and calls into it).
//!
//! It is a library so that `fuzz/` can link the scene parser: `fuzz/fuzz_targets/scene_parser.rs` feeds
//! arbitrary text to [`scene::parse`].

pub mod error;
pub mod evolver_relax;
pub mod figures;
pub mod mesh_out;
mod output;
pub mod peers;
mod plot;
mod render;
mod report;
pub mod scene;
