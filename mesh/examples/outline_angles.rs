//! Measures the facets touching the fluid-solid outline of composite meshes: facet count,
//! minimum angle at the outline (both sides), longest fluid edge at the outline and where the
//! worst facet sits. Usage: `cargo run --release -p mesh --example outline_angles [t/R ...]`
//! (`0` = default spacing); prints one markdown row per (α, φs, t/R).

use mesh::{composite_vesicle, geometry, CompositeSpec, Region, VertexClass};
use std::time::Instant;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("t/R values"))
        .collect();
    let ts = if args.is_empty() {
        vec![0.0, 1e-3, 1e-4]
    } else {
        args
    };
    println!("| α | φs | t/R | facets | min angle at outline (°) | worst at θ/(π/6), side | max fluid edge / (√(tR)/3) | build (s) |");
    println!("|---|---|---|---|---|---|---|---|");
    for &t in &ts {
        for alpha in [1.0, 1.4, 2.1, 2.8, 3.5] {
            for phi_s in [0.01, 0.02, 0.08, 0.2] {
                if let Ok(only) = std::env::var("ONLY") {
                    if only != format!("{alpha}/{phi_s}") {
                        continue;
                    }
                }
                let mut spec = CompositeSpec::new(alpha, phi_s, 5000);
                if t > 0.0 {
                    spec = spec.with_boundary_layer(t);
                }
                let start = Instant::now();
                let m = match composite_vesicle(&spec) {
                    Ok(m) => m,
                    Err(e) => {
                        println!("| {alpha} | {phi_s} | {t:e} | error: {e} |");
                        continue;
                    }
                };
                let secs = start.elapsed().as_secs_f64();
                let s = &m.surface;
                let on = |v: u32| s.vertex_classes()[v as usize] == VertexClass::Boundary;
                let mut worst = (f64::INFINITY, 0usize);
                let mut edge = 0.0f64;
                for (f, tri) in s.triangles().iter().enumerate() {
                    if !tri.iter().any(|&v| on(v)) {
                        continue;
                    }
                    let a = geometry::facet_min_angle(s.positions(), *tri);
                    if a < worst.0 {
                        worst = (a, f);
                    }
                    if s.regions()[f] == Region::Fluid {
                        for k in 0..3 {
                            let (a, b) = (tri[k], tri[(k + 1) % 3]);
                            if on(a) || on(b) {
                                edge = edge.max(
                                    (s.positions()[a as usize] - s.positions()[b as usize]).norm(),
                                );
                            }
                        }
                    }
                }
                let tri = s.triangles()[worst.1];
                if std::env::var("DETAIL").is_ok() {
                    for &v in &tri {
                        let p = s.positions()[v as usize];
                        let th = p.y.atan2(p.x);
                        eprintln!(
                            "  v {v} {:?} θ/(π/6) {:.4} r-r(θ) {:.3e}",
                            s.vertex_classes()[v as usize],
                            th / (std::f64::consts::PI / 6.0),
                            p.x.hypot(p.y) - m.outline.radius(th)
                        );
                    }
                    let q = tri.map(|v| s.positions()[v as usize]);
                    eprintln!(
                        "  outline edge {:.3e}, edges {:.3e} {:.3e} {:.3e}",
                        m.outline_edge,
                        (q[1] - q[0]).norm(),
                        (q[2] - q[1]).norm(),
                        (q[0] - q[2]).norm()
                    );
                }
                let c = tri
                    .iter()
                    .map(|&v| s.positions()[v as usize])
                    .sum::<nalgebra::Vector3<f64>>()
                    / 3.0;
                let th = c.y.atan2(c.x).rem_euclid(std::f64::consts::PI / 3.0);
                let th = th.min(std::f64::consts::PI / 3.0 - th) / (std::f64::consts::PI / 6.0);
                let side = if s.regions()[worst.1] == Region::Solid {
                    "solid"
                } else {
                    "fluid"
                };
                let ratio = if t > 0.0 {
                    format!("{:.3}", edge / (t.sqrt() / 3.0))
                } else {
                    "-".to_string()
                };
                println!(
                    "| {alpha} | {phi_s} | {t:e} | {} | {:.2} | {th:.3} {side} | {ratio} | {secs:.2} |",
                    s.n_facets(),
                    worst.0.to_degrees()
                );
            }
        }
    }
}
