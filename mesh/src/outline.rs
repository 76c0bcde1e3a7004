//! The six-fold solid outline of eq M1 (= eq S3):
//! `r(θ) = r0 + ½ a r0 cos 6θ − (1/10) a r0 cos 12θ`.
//!
//! # Shape ratio
//! With `c = cos 6θ`, `cos 12θ = 2c² − 1` and `r/r0 = 1 + a/10 + (a/2) c − (a/5) c²`, whose
//! derivative in `c`, `a/2 − 2ac/5`, is positive on `[−1, 1]`; so the outer radius is
//! `r(0) = r0 (1 + 2a/5)` (petal tips, θ = kπ/3) and the inner radius `r(π/6) = r0 (1 − 3a/5)`
//! (notches), and the diameter-to-core ratio is `α = (5 + 2a)/(5 − 3a)`, inverted by
//! `a = 5(α − 1)/(2 + 3α)` (α = 1 ↔ a = 0, α = 3.5 ↔ a = 1). The outline is a simple curve
//! for `0 ≤ a < 5/3`.
//!
//! # Exact area
//! `A = ½ ∫₀^{2π} r² dθ`. Expanding,
//! `r²/r0² = 1 + a cos 6θ − (a/5) cos 12θ + (a²/4) cos² 6θ + (a²/100) cos² 12θ − (a²/10) cos 6θ cos 12θ`.
//! Over a full period `∫ cos kθ = 0`, `∫ cos² kθ = π` and `∫ cos 6θ cos 12θ = 0`, so
//! `A = ½ r0² (2π + π a²/4 + π a²/100) = π r0² (1 + a²/8 + a²/200)`.
//!
//! # Perimeter
//! `P = ∫₀^{2π} √(r² + r'²) dθ` has no closed form; the integrand is smooth and periodic, so the
//! trapezoidal rule converges exponentially ([`Outline::perimeter`] reaches 1e-12).

use crate::error::{MeshError, Result};
use std::f64::consts::PI;

/// Morphology class of the outline by its shape ratio α (main text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeClass {
    /// α = 1.
    Circle,
    /// 1 < α ≤ 1.15: compact, hexagon-like.
    Compact,
    /// 1.15 < α ≤ 1.8: six-armed star.
    SixArmedStar,
    /// α > 1.8: petaled flower.
    PetaledFlower,
}

/// Shape parameter `a` from the diameter-to-core ratio, `a = 5(α − 1)/(2 + 3α)`.
///
/// ```
/// assert!((mesh::outline::a_from_alpha(3.5) - 1.0).abs() < 1e-15);
/// assert_eq!(mesh::outline::a_from_alpha(1.0), 0.0);
/// ```
pub fn a_from_alpha(alpha: f64) -> f64 {
    5.0 * (alpha - 1.0) / (2.0 + 3.0 * alpha)
}

/// Diameter-to-core ratio from the shape parameter, `α = (5 + 2a)/(5 − 3a)` (eq M1).
pub fn alpha_from_a(a: f64) -> f64 {
    (5.0 + 2.0 * a) / (5.0 - 3.0 * a)
}

/// The outline `r(θ)` of eq M1 with shape parameter `a` and scale `r0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// Shape parameter `a` (0 = circle, 1 = α 3.5).
    pub a: f64,
    /// Scale `r0`.
    pub r0: f64,
}

impl Outline {
    /// Outline with diameter-to-core ratio `alpha ∈ [1, 10]` and scale `r0 > 0`.
    pub fn from_alpha(alpha: f64, r0: f64) -> Result<Self> {
        if !(1.0..=10.0).contains(&alpha) {
            return Err(MeshError::OutOfRange {
                field: "alpha",
                value: alpha,
                range: "[1, 10]",
            });
        }
        if !(r0 > 0.0 && r0.is_finite()) {
            return Err(MeshError::OutOfRange {
                field: "r0",
                value: r0,
                range: "(0, inf)",
            });
        }
        Ok(Outline {
            a: a_from_alpha(alpha),
            r0,
        })
    }

    /// Outline with ratio `alpha` scaled so that it encloses `area` exactly.
    ///
    /// ```
    /// let o = mesh::Outline::with_area(2.1, 0.5).unwrap();
    /// assert!((o.area() - 0.5).abs() < 1e-15);
    /// ```
    pub fn with_area(alpha: f64, area: f64) -> Result<Self> {
        if !(area > 0.0 && area.is_finite()) {
            return Err(MeshError::OutOfRange {
                field: "area",
                value: area,
                range: "(0, inf)",
            });
        }
        let unit = Outline::from_alpha(alpha, 1.0)?;
        Ok(Outline {
            a: unit.a,
            r0: (area / unit.area()).sqrt(),
        })
    }

    /// Diameter-to-core ratio α.
    pub fn alpha(&self) -> f64 {
        alpha_from_a(self.a)
    }
    /// `r(θ)` of eq M1.
    pub fn radius(&self, theta: f64) -> f64 {
        self.r0 * (1.0 + 0.5 * self.a * (6.0 * theta).cos() - 0.1 * self.a * (12.0 * theta).cos())
    }
    /// `dr/dθ`.
    pub fn radius_derivative(&self, theta: f64) -> f64 {
        self.r0 * (-3.0 * self.a * (6.0 * theta).sin() + 1.2 * self.a * (12.0 * theta).sin())
    }
    /// `d²r/dθ²`.
    pub fn radius_second_derivative(&self, theta: f64) -> f64 {
        self.r0 * (-18.0 * self.a * (6.0 * theta).cos() + 14.4 * self.a * (12.0 * theta).cos())
    }
    /// Curvature of the outline, `|r² + 2r'² − r r''| / (r² + r'²)^{3/2}`.
    pub fn curvature(&self, theta: f64) -> f64 {
        let (r, d1, d2) = (
            self.radius(theta),
            self.radius_derivative(theta),
            self.radius_second_derivative(theta),
        );
        (r * r + 2.0 * d1 * d1 - r * d2).abs() / (r * r + d1 * d1).powf(1.5)
    }
    /// Point `r(θ) (cos θ, sin θ)`.
    pub fn point(&self, theta: f64) -> [f64; 2] {
        let r = self.radius(theta);
        [r * theta.cos(), r * theta.sin()]
    }
    /// Arc-length element `√(r² + r'²)`.
    pub fn speed(&self, theta: f64) -> f64 {
        self.radius(theta).hypot(self.radius_derivative(theta))
    }
    /// Outer radius `r0 (1 + 2a/5)` (petal tips).
    pub fn outer_radius(&self) -> f64 {
        self.r0 * (1.0 + 0.4 * self.a)
    }
    /// Inner radius `r0 (1 − 3a/5)` (notches).
    pub fn inner_radius(&self) -> f64 {
        self.r0 * (1.0 - 0.6 * self.a)
    }
    /// Exact enclosed area `π r0² (1 + a²/8 + a²/200)` (derived in the module docs).
    pub fn area(&self) -> f64 {
        PI * self.r0 * self.r0 * (1.0 + self.a * self.a / 8.0 + self.a * self.a / 200.0)
    }
    /// Enclosed area `½ ∫ r² dθ` by the trapezoidal rule with `n` points (exact for n > 24).
    pub fn area_by_quadrature(&self, n: usize) -> f64 {
        let h = 2.0 * PI / n as f64;
        0.5 * h
            * (0..n)
                .map(|k| self.radius(k as f64 * h).powi(2))
                .sum::<f64>()
    }
    /// Perimeter `∫ √(r² + r'²) dθ` by the periodic trapezoidal rule (error below 1e-12
    /// relative for `a ≤ 1.5`; checked against a doubled rule in the tests).
    pub fn perimeter(&self) -> f64 {
        self.perimeter_by_quadrature(8192)
    }
    /// Perimeter by the trapezoidal rule with `n` points over the full period.
    pub fn perimeter_by_quadrature(&self, n: usize) -> f64 {
        let h = 2.0 * PI / n as f64;
        h * (0..n).map(|k| self.speed(k as f64 * h)).sum::<f64>()
    }
    /// Morphology class by α (main text: 1 circle, ≤ 1.15 compact, 1.15–1.8 star, > 1.8 flower).
    pub fn shape_class(&self) -> ShapeClass {
        shape_class(self.alpha())
    }
    /// Whether the point `(x, y)` lies inside the outline.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x.hypot(y) < self.radius(y.atan2(x))
    }
}

/// Morphology class by α.
///
/// ```
/// use mesh::outline::{shape_class, ShapeClass};
/// assert_eq!(shape_class(1.0), ShapeClass::Circle);
/// assert_eq!(shape_class(1.1), ShapeClass::Compact);
/// assert_eq!(shape_class(1.7), ShapeClass::SixArmedStar);
/// assert_eq!(shape_class(3.5), ShapeClass::PetaledFlower);
/// ```
pub fn shape_class(alpha: f64) -> ShapeClass {
    if (alpha - 1.0).abs() < 1e-12 {
        ShapeClass::Circle
    } else if alpha <= 1.15 {
        ShapeClass::Compact
    } else if alpha <= 1.8 {
        ShapeClass::SixArmedStar
    } else {
        ShapeClass::PetaledFlower
    }
}
