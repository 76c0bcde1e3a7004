//! Energy terms and constraint functionals assembled over a mesh.

pub mod area;
pub mod bending;
pub mod line;
pub mod strain;
pub mod total;

/// Row-major 9×9 (symmetric) to a flat column-major array.
pub(crate) fn flat9(h: &[[f64; 9]; 9]) -> [f64; 81] {
    let mut out = [0.0; 81];
    for c in 0..9 {
        for r in 0..9 {
            out[c * 9 + r] = h[r][c];
        }
    }
    out
}
