//! Energy terms and constraint functionals assembled over a mesh.

pub mod area;
pub mod bending;
pub mod line;
pub mod strain;
pub mod total;
