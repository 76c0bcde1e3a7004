//! Helpers shared by the cross-crate test files (each file is its own crate; `mod common;` includes this one).

/// The prolate start of `minimize/tests/vesicle.rs`: an icosphere stretched along z and
/// squeezed along x, so that ∇A and ∇V are independent.
pub fn prolate_start(subdivisions: u32) -> mesh::Surface {
    let mut surface = mesh::icosphere(subdivisions).unwrap();
    for p in surface.positions_mut() {
        p.z *= 1.25;
        p.x *= 0.95;
    }
    surface
}
