//! Edge-length targets of the composite mesh: the curvature-aware spacing of the outline samples
//! and the graded size field of the band around them (SI section 4, step 2).

use super::CompositeSpec;
use crate::outline::Outline;
use crate::planar;
use std::f64::consts::PI;

/// Spacing of the flat top's mirror-line vertices relative to the size field. The mirror-line
/// edges are constraint edges that the angle refinement may not split; sampled at the full
/// size, interior triangles next to them keep circumcenters inside their diametral circles
/// and stay skinny (measured 10.8° at α 2.77, φs 0.195; 14.5° worst over 80 random specs at
/// 0.7).
pub(super) const MIRROR_SPACING: f64 = 0.7;

/// Growth rate of the size field away from outline samples finer than the band spacing.
const FAST_GRADING: f64 = 0.5;

const C_CURV: f64 = 0.4;
const C_CREASE: f64 = 0.5;
const GROWTH: f64 = 0.25;

/// The angle of the fundamental wedge, π/6.
pub(super) const WEDGE: f64 = PI / 6.0;

/// The size targets of one mesh: background edge h_bg, outline edge h0, grading γ, and the
/// outline samples θ_k (over the wedge `0 ≤ θ ≤ π/6`) spaced by the curvature-aware
/// [`OutlineSpacing`] h(θ) ≤ h0: the notches of strongly petaled outlines (radius of curvature
/// 0.005 r0 at α = 3.5) and the narrow fluid creases between petals are resolved.
pub(super) struct Sizing {
    pub h_bg: f64,
    pub h0: f64,
    pub gamma: f64,
    spacing: OutlineSpacing,
    pub thetas: Vec<f64>,
}

impl Sizing {
    /// The sizes of `spec` around the first-guess outline `guess` on a flat top of radius `rho`.
    pub fn new(spec: &CompositeSpec, guess: &Outline, rho: f64) -> Self {
        let h0 = spec.outline_edge_for(guess);
        let spacing = OutlineSpacing::new(guess, h0, rho, spec.refinement);
        let thetas: Vec<f64> = planar::sample_by_size(&|u| guess.speed(u * WEDGE) * WEDGE, &|u| {
            spacing.at(u * WEDGE)
        })
        .into_iter()
        .map(|u| u * WEDGE)
        .collect();
        Sizing {
            h_bg: spec.background_edge(),
            h0,
            gamma: spec.grading,
            spacing,
            thetas,
        }
    }

    /// The outline points `line` (one per θ_k) with the spacing at each.
    pub fn sized(&self, line: impl Iterator<Item = [f64; 2]>) -> Vec<([f64; 2], f64)> {
        line.zip(&self.thetas)
            .map(|(p, &t)| (p, self.spacing.at(t)))
            .collect()
    }

    /// The size field of the flat top at `p` around the sized outline samples.
    pub fn top(&self, p: [f64; 2], samples: &[([f64; 2], f64)]) -> f64 {
        self.h_bg.min(graded_size(p, samples, self.gamma, self.h0))
    }
}

/// Graded size over the outline samples `(P_k, h_k)`: `min_k min(h_k + γ_f d_k, max(h_k, h0) + γ d_k)`
/// with `d_k = |p − P_k|`. The band grows by γ per unit distance from the outline spacing `h0`;
/// where the outline is sampled finer than `h0` (notches, creases, curved tips) the size first
/// returns to `h0` at the faster rate `γ_f = max(γ, FAST_GRADING)`, so that resolving a notch
/// does not refine a wide disk around it.
fn graded_size(p: [f64; 2], samples: &[([f64; 2], f64)], gamma: f64, h0: f64) -> f64 {
    let fast = gamma.max(FAST_GRADING);
    samples
        .iter()
        .map(|(q, h)| {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            (h + fast * d).min(h.max(h0) + gamma * d)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Curvature-aware spacing of the outline samples over the wedge `0 ≤ θ ≤ π/6`.
///
/// The raw size at θ is the smallest of `h0`, `C_CURV ρ(θ)` (ρ the radius of curvature of
/// eq M1, so each outline edge turns by at most `C_CURV` radians), `C_CREASE √(d² + ρ_n²)`
/// (d the distance to the mirror line θ = π/6 and ρ_n the notch radius: the fluid crease
/// between two petals is 2d wide, and the band's offset row must fit inside it) and half the
/// gap to the rim, and at most a quarter of the wedge's arc. It is then limited to grow by at
/// most `GROWTH` per unit arc length, so that adjacent outline edges differ by a ratio of at
/// most about `1 + GROWTH`.
struct OutlineSpacing {
    theta: Vec<f64>,
    h: Vec<f64>,
}

impl OutlineSpacing {
    /// The spacing for outline edge `h0` with every geometric bound and the growth rate
    /// divided by `refinement` (the table of `h0 · refinement`, divided by `refinement`: all
    /// bounds are sizes and the growth limit is homogeneous, so this scales the whole spacing).
    fn new(outline: &Outline, h0: f64, rho: f64, refinement: f64) -> Self {
        let mut spacing = Self::unrefined(outline, h0 * refinement, rho);
        spacing.h.iter_mut().for_each(|h| *h /= refinement);
        spacing
    }

    fn unrefined(outline: &Outline, h0: f64, rho: f64) -> Self {
        let n = 4000;
        let theta: Vec<f64> = (0..=n).map(|i| WEDGE * i as f64 / n as f64).collect();
        let s: Vec<f64> = std::iter::once(0.0)
            .chain(theta.windows(2).scan(0.0, |acc, w| {
                *acc += outline.speed(0.5 * (w[0] + w[1])) * (w[1] - w[0]);
                Some(*acc)
            }))
            .collect();
        let raw = raw_sizes(outline, &theta, s[n], h0, rho);
        // The curvature of eq M1 varies faster than the spacing near the notches (×14 over
        // the last 5% of the wedge at α = 3.5): bound each edge by the smallest raw size
        // within one edge length on either side, so no edge spans a sharper stretch.
        let mut h = window_min(&s, &raw, &raw);
        grade(&s, &mut h);
        // Uniform spacing over the two edges next to each mirror line, where the band ends in
        // an isosceles right triangle whose neighbour needs equal edges.
        for end in [0, n] {
            let reach = 2.5 * h[end];
            let near: Vec<usize> = (0..=n)
                .filter(|&i| (s[i] - s[end]).abs() <= reach)
                .collect();
            let m = near.iter().map(|&i| h[i]).fold(f64::INFINITY, f64::min);
            for i in near {
                h[i] = m;
            }
        }
        grade(&s, &mut h);
        OutlineSpacing { theta, h }
    }

    /// Spacing at θ (linear interpolation in the table).
    fn at(&self, t: f64) -> f64 {
        let n = self.theta.len() - 1;
        let x = (t / self.theta[n]).clamp(0.0, 1.0) * n as f64;
        let i = (x.floor() as usize).min(n - 1);
        let f = x - i as f64;
        self.h[i] * (1.0 - f) + self.h[i + 1] * f
    }
}

/// The pointwise bounds of [`OutlineSpacing`] at each θ of the table (`arc` the outline's arc
/// length over the wedge).
fn raw_sizes(outline: &Outline, theta: &[f64], arc: f64, h0: f64, rho: f64) -> Vec<f64> {
    let rho_notch = 1.0 / outline.curvature(WEDGE);
    theta
        .iter()
        .map(|&t| {
            let r = outline.radius(t);
            let d = r * (WEDGE - t).sin();
            let curv = outline.curvature(t);
            let mut v = h0
                .min(C_CREASE * d.hypot(rho_notch))
                .min(0.5 * (rho - r))
                .min(arc / 4.0);
            if curv > 0.0 {
                v = v.min(C_CURV / curv);
            }
            v
        })
        .collect()
}

/// Limits the growth of `h` to `GROWTH` per unit arc length `s`, forwards then backwards.
fn grade(s: &[f64], h: &mut [f64]) {
    let n = h.len() - 1;
    for i in 1..=n {
        h[i] = h[i].min(h[i - 1] + GROWTH * (s[i] - s[i - 1]));
    }
    for i in (0..n).rev() {
        h[i] = h[i].min(h[i + 1] + GROWTH * (s[i + 1] - s[i]));
    }
}

/// `out[i] = min { v[j] : |s[j] − s[i]| ≤ radius[i] }` on the increasing grid `s`.
fn window_min(s: &[f64], v: &[f64], radius: &[f64]) -> Vec<f64> {
    (0..s.len())
        .map(|i| {
            let lo = s.partition_point(|&x| x < s[i] - radius[i]);
            let hi = s.partition_point(|&x| x <= s[i] + radius[i]);
            v[lo..hi].iter().copied().fold(f64::INFINITY, f64::min)
        })
        .collect()
}
