#![doc = include_str!("../README.md")]

pub mod composite;
pub mod error;
pub mod geometry;
pub mod io;
pub mod outline;
mod planar;
pub mod sphere;
pub mod surface;
pub mod topology;
pub mod transfer;

pub use composite::{composite_vesicle, CompositeMesh, CompositeSpec, WedgeSymmetry};
pub use error::{MeshError, Result};
pub use outline::{Outline, ShapeClass};
pub use sphere::{geodesic_sphere, icosahedron, icosphere};
pub use surface::Surface;
pub use topology::{Region, Topology, VertexClass};
