//! Facet counts of composite meshes against the target: `cargo run --release -p mesh --example facet_counts`.

use mesh::{composite_vesicle, CompositeSpec};

fn main() {
    println!("| α | φs | target | facets | whole-mesh min angle (°) |");
    println!("|---|---|---|---|---|");
    for alpha in [1.0, 2.1, 3.5] {
        for phi_s in [0.02, 0.04, 0.2] {
            for target in [1000, 5000, 30000, 100000] {
                let m = composite_vesicle(&CompositeSpec::new(alpha, phi_s, target)).unwrap();
                println!(
                    "| {alpha} | {phi_s} | {target} | {} | {:.2} |",
                    m.surface.n_facets(),
                    m.surface.min_angle().to_degrees()
                );
            }
        }
    }
}
