//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// Least-squares slope of log(err) against log(h).
pub fn convergence_order(h: &[f64], err: &[f64]) -> f64 {
    let n = h.len() as f64;
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Mean edge length of a surface.
pub fn mean_edge(s: &mesh::Surface) -> f64 {
    let l = s.edge_lengths();
    l.iter().sum::<f64>() / l.len() as f64
}
