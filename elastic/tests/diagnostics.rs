//! Diagnostics: Gauss–Bonnet split, energy split, vertex densities.

mod common;

use common::*;
use elastic::diagnostics::{energy_split, gaussian_curvature, vertex_densities};
use elastic::{Functional, Parameters};
use std::f64::consts::PI;

#[test]
fn gaussian_curvature_split_sums_to_4pi_and_flat_solid_has_none() {
    let (s, reference) = capped_sphere(3, 0.6);
    // flatten the solid interior onto its reference plane: a developable (flat) solid
    let mut x = flat(&s);
    for (v, c) in s.vertex_classes().iter().enumerate() {
        if *c != mesh::VertexClass::Fluid {
            x[3 * v + 2] = reference[v].z;
        }
    }
    let k = gaussian_curvature(&s, &x).unwrap();
    assert!(
        (k.total() - 4.0 * PI).abs() < 1e-10,
        "Gauss-Bonnet: {}",
        k.total()
    );
    assert!(k.solid.abs() < 1e-12, "flat solid has K = {}", k.solid);
    assert!((k.fluid_with_boundary() - 4.0 * PI).abs() < 1e-10);
}

#[test]
fn energy_split_adds_up_to_total() {
    let (s, m, x0) = capped_model(
        2,
        0.6,
        &Parameters {
            line_tension: 0.3,
            ..Parameters::default()
        },
    );
    let x = perturbed(&x0, 0.01, 5);
    let split = energy_split(&s, &m, &x).unwrap();
    let total = m.energy.value(&x).unwrap();
    assert!((split.total() - total).abs() < 1e-12 * total);
    assert!(split.solid_bending > 0.0 && split.fluid_bending > split.solid_bending);
    let d = vertex_densities(&s, &m, &x).unwrap();
    assert!(d
        .strain
        .iter()
        .zip(s.vertex_classes())
        .all(|(e, c)| (*c == mesh::VertexClass::Fluid) == (*e == 0.0)));
}
