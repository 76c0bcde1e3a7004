//! Where two layers compute the same quantity, they agree.

use std::sync::Arc;

use elastic::{diagnostics, flatten, Functional, Model, Parameters};
use mesh::{composite_vesicle, CompositeSpec, Outline};
use phase::{equilibrium_area::relative_equilibrium_area_equal_kappa, Membrane, SolidFraction};
use tension::{EquilibriumArea, PhysicalProperties};

/// Eq 1B: the phase layer's closed form for κ_F = κ_S and the tension layer's A_eq agree for 30/50/70 wt%.
#[test]
fn equilibrium_area_phase_closed_form_equals_tension_layer() {
    let props = PhysicalProperties::default();
    for w in [30.0, 50.0, 70.0] {
        let m = Membrane::from_wt_percent(w).unwrap();
        let a = EquilibriumArea::new(Arc::new(m.clone()) as Arc<dyn SolidFraction>, props, 40.0)
            .unwrap();
        for t in [40.0, 38.0, 35.0, 30.0, 25.0, 22.0] {
            let ours = relative_equilibrium_area_equal_kappa(&m, t, 40.0, 0.005, 0.17).unwrap();
            let theirs = a.area(t).unwrap();
            assert!(
                (ours - theirs).abs() < 1e-12,
                "{w} wt% at {t} °C: {ours} vs {theirs}"
            );
        }
    }
}

/// The composite mesh of `mesh` as the `elastic` model sees it before relaxation: the flat solid is its own
/// reference (zero strain), carries no Gaussian curvature, the angle deficits add up to 4π (Gauss-Bonnet), and the
/// solid-area constraint equals φs · 4πR².
#[test]
fn unrelaxed_composite_vesicle_is_unstrained_and_flat() {
    for (alpha, phi) in [(1.0, 0.02), (2.1, 0.08)] {
        let cm = composite_vesicle(&CompositeSpec::new(alpha, phi, 2000)).unwrap();
        let model = Model::from_composite(&cm, &Parameters::default()).unwrap();
        let x = flatten(cm.surface.positions());
        let strain = model.strain.value(&x).unwrap();
        assert!(strain.abs() < 1e-12, "strain {strain}");
        let k = diagnostics::gaussian_curvature(&cm.surface, &x).unwrap();
        assert!(
            k.solid.abs() < 1e-12,
            "solid Gaussian curvature {}",
            k.solid
        );
        assert!((k.total() - 4.0 * std::f64::consts::PI).abs() < 1e-10);
        let solid_area = model.solid_area.value(&x).unwrap();
        assert!((solid_area - phi * 4.0 * std::f64::consts::PI).abs() < 1e-3 * solid_area);
        let total = model.solid_area.value(&x).unwrap() + model.fluid_area.value(&x).unwrap();
        assert!(
            (total - 4.0 * std::f64::consts::PI).abs() < 1e-9,
            "total area {total}"
        );
    }
}

/// The perimeter behind the line energy is the same in `morphology` (selection) and `elastic` (continuum line
/// energy), and the meshed boundary (a polygon on the outline, rescaled so that it encloses exactly φs) is within
/// 1% of it.
#[test]
fn line_energy_perimeter_is_shared() {
    for (alpha, phi) in [(1.0, 0.02), (1.4, 0.04), (3.5, 0.08)] {
        let p_morph = morphology::line_energy::reduced_perimeter(alpha, phi).unwrap();
        let outline = Outline::with_area(alpha, 4.0 * std::f64::consts::PI * phi).unwrap();
        let p_elastic = elastic::model::continuum_line_energy(1.0, &outline);
        assert!((p_morph - p_elastic).abs() < 1e-12 * p_morph);
        let cm = composite_vesicle(&CompositeSpec::new(alpha, phi, 4000)).unwrap();
        let meshed = cm.surface.boundary_length();
        assert!(
            (meshed - p_morph).abs() < 0.01 * p_morph,
            "{alpha} {phi}: {meshed} vs {p_morph}"
        );
    }
}
