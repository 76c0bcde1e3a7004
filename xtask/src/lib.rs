#![doc = include_str!("../README.md")]

pub mod engine;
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
pub mod shard;
pub mod work_precision_minimizer;
