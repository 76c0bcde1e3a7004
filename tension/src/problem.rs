//! The tension problem of eq 5 as one value: membrane, vesicle, cooling program, properties and
//! model switches. Every solver in this crate accepts it.
//!
//! State y = (u, ℓ) with u = A' − 1 the areal strain (τ = K_a u, eq 2A) and ℓ = ln(A_eq(T)/A_eq(T0)):
//!
//! du/dt = −k'' u − (1 + u) κ'(T) dT/dt   (eq 5 written for u = A' − 1),
//! dℓ/dt = κ'(T) dT/dt                     (eq 1B along the cooling program),
//!
//! with u(0) = 0 (a zero-tension sphere at the start temperature) and ℓ(0) = 0.

use crate::cooling::CoolingProgram;
use crate::equilibrium::{effective_expansivity, EquilibriumArea};
use crate::error::{non_negative, positive, TensionError};
use crate::membrane::SolidFraction;
use crate::properties::PhysicalProperties;
use crate::relaxation::relaxation_rate_per_s;
use std::sync::Arc;

/// Which membrane area enters k'' of eq 6.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RelaxationArea {
    /// k'' with A_eq(T0), constant (the paper's treatment, default).
    #[default]
    Initial,
    /// Refinement named in the paper: k''(t) = 16π℘K_a/(ρ A_eq(T(t))) = k''(T0) · A_eq(T0)/A_eq(T).
    Current,
}

/// Membrane water permeability model (eq 4).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PermeabilityModel {
    /// ℘ = ℘_f, the fluid value of Table 1 (default).
    #[default]
    Fluid,
    /// ℘ = φs ℘_s + (1 − φs) ℘_f (eq 4 text), with the solid permeability `solid_um_per_s` (P_f
    /// units, µm/s): k'' is multiplied by 1 − φs + φs ℘_s/℘_f.
    Mixed {
        /// Osmotic permeability of the solid phase (µm/s).
        solid_um_per_s: f64,
    },
}

/// Optional lysis: when τ reaches `lysis_tension_mn_per_m` the vesicle vents and τ drops to
/// `residual_tension_mn_per_m`; cooling continues and the events are counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LysisModel {
    /// Lysis tension (mN/m); measured values lie in 7-10 mN/m.
    pub lysis_tension_mn_per_m: f64,
    /// Tension right after venting (mN/m), below the lysis tension.
    pub residual_tension_mn_per_m: f64,
}

impl Default for LysisModel {
    fn default() -> Self {
        Self {
            lysis_tension_mn_per_m: 8.0,
            residual_tension_mn_per_m: 0.0,
        }
    }
}

/// Model switches; the default is the paper's model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelOptions {
    /// Area in k'' (eq 6).
    pub relaxation_area: RelaxationArea,
    /// Permeability model (eq 4).
    pub permeability: PermeabilityModel,
    /// Lysis model, off by default.
    pub lysis: Option<LysisModel>,
}

impl ModelOptions {
    /// True when k'' is a constant (required by the convolution solver).
    pub fn constant_relaxation(&self) -> bool {
        self.relaxation_area == RelaxationArea::Initial
            && self.permeability == PermeabilityModel::Fluid
    }

    fn validate(&self) -> Result<(), TensionError> {
        if let PermeabilityModel::Mixed { solid_um_per_s } = self.permeability {
            non_negative("permeability.solid_um_per_s", solid_um_per_s)?;
        }
        if let Some(l) = self.lysis {
            positive("lysis.lysis_tension_mn_per_m", l.lysis_tension_mn_per_m)?;
            non_negative(
                "lysis.residual_tension_mn_per_m",
                l.residual_tension_mn_per_m,
            )?;
            if l.residual_tension_mn_per_m >= l.lysis_tension_mn_per_m {
                return Err(TensionError::InvalidParameter {
                    field: "lysis.residual_tension_mn_per_m",
                    value: l.residual_tension_mn_per_m,
                    valid: "below lysis.lysis_tension_mn_per_m",
                });
            }
        }
        Ok(())
    }
}

/// Composition data that eq 9 needs beyond φs(T): z_A and the liquidus slope S_liq = dT/dx_A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiquidusData {
    /// Overall DPPC mole fraction z_A.
    pub dppc_mole_fraction: f64,
    /// S_liq = dT/dx_A of the liquidus at x_A = z_A (K per unit mole fraction).
    pub liquidus_slope_k: f64,
}

/// Right-hand side value and Jacobian of the state (u, ℓ) at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RhsEval {
    pub f: [f64; 2],
    /// ∂f_u/∂u and ∂f_u/∂ℓ (the ℓ row of the Jacobian is zero).
    pub j_uu: f64,
    pub j_ul: f64,
}

/// One tension problem (eq 5): what every solver of this crate accepts.
///
/// ```
/// use std::sync::Arc;
/// use tension::{CoolingProgram, LinearLiquidus, ModelOptions, PhysicalProperties, TensionProblem};
/// let membrane = Arc::new(LinearLiquidus::new(0.517, 0.95, 46.4 / 69.6, 36.0, 30.0).unwrap());
/// let cooling = CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap();
/// let p = TensionProblem::new(membrane, 30.0, cooling, PhysicalProperties::default(),
///                             ModelOptions::default()).unwrap();
/// assert!((p.k_double_prime_per_s() - 0.0013).abs() < 5e-5);
/// assert!((p.liquidus_entry_time_s().unwrap() - 800.0).abs() < 1e-9); // 4 K at 0.3 K/min
/// ```
#[derive(Clone)]
pub struct TensionProblem {
    membrane: Arc<dyn SolidFraction>,
    diameter_um: f64,
    cooling: CoolingProgram,
    props: PhysicalProperties,
    model: ModelOptions,
    liquidus: Option<LiquidusData>,
    k0: f64,
    start_c: f64,
    phi0: f64,
    equilibrium: EquilibriumArea,
    segment_times: Vec<f64>,
    entry_time: Option<f64>,
}

impl std::fmt::Debug for TensionProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TensionProblem")
            .field("diameter_um", &self.diameter_um)
            .field("cooling", &self.cooling)
            .field("props", &self.props)
            .field("model", &self.model)
            .field("k0", &self.k0)
            .finish_non_exhaustive()
    }
}

impl TensionProblem {
    /// Build and validate a problem. The vesicle is a zero-tension sphere at the cooling
    /// program's start temperature.
    pub fn new(
        membrane: Arc<dyn SolidFraction>,
        diameter_um: f64,
        cooling: CoolingProgram,
        props: PhysicalProperties,
        model: ModelOptions,
    ) -> Result<Self, TensionError> {
        props.validate()?;
        model.validate()?;
        let k0 = relaxation_rate_per_s(&props, diameter_um)?;
        let start_c = cooling.start_temperature_c();
        let (lo, _hi) = cooling.temperature_span_c();
        let (vlo, vhi) = membrane.valid_range_c();
        let t_liq = membrane.liquidus_temperature_c();
        if lo < vlo && lo < t_liq {
            return Err(TensionError::InvalidInput {
                field: "cooling",
                reason: format!(
                    "reaches {lo} °C, below the phase model's valid range [{vlo}, {vhi}] °C"
                ),
            });
        }
        let equilibrium = EquilibriumArea::new(membrane.clone(), props, start_c)?;
        let phi0 = equilibrium.phi_reference();
        let end = cooling.end_time_s();
        let mut times = vec![0.0, end];
        times.extend(cooling.joint_times_s());
        for b in membrane.breakpoints_c() {
            times.extend(cooling.crossing_times_s(b));
        }
        times.sort_by(f64::total_cmp);
        let min_gap = 1e-9 * end.max(1.0);
        let mut segment_times: Vec<f64> = Vec::with_capacity(times.len());
        for t in times {
            if t < 0.0 || t > end {
                continue;
            }
            match segment_times.last() {
                Some(&last) if t - last <= min_gap => {}
                _ => segment_times.push(t),
            }
        }
        if let Some(last) = segment_times.last_mut() {
            *last = end;
        }
        let entry_time = if start_c <= t_liq {
            Some(0.0)
        } else {
            cooling.crossing_times_s(t_liq).first().copied()
        };
        Ok(Self {
            membrane,
            diameter_um,
            cooling,
            props,
            model,
            liquidus: None,
            k0,
            start_c,
            phi0,
            equilibrium,
            segment_times,
            entry_time,
        })
    }

    /// A problem for a `phase` membrane, with z_A and S_liq attached for eq 9.
    ///
    /// ```
    /// use tension::*;
    /// let m = Membrane::from_wt_percent(70.0).unwrap();
    /// let p = TensionProblem::for_membrane(m, 30.0, CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
    ///                                      PhysicalProperties::default(), ModelOptions::default()).unwrap();
    /// assert!(p.liquidus_data().unwrap().liquidus_slope_k > 0.0);
    /// ```
    pub fn for_membrane(
        membrane: crate::membrane::Membrane,
        diameter_um: f64,
        cooling: CoolingProgram,
        props: PhysicalProperties,
        model: ModelOptions,
    ) -> Result<Self, TensionError> {
        let data = LiquidusData {
            dppc_mole_fraction: membrane.dppc_mole_fraction(),
            liquidus_slope_k: membrane.liquidus_slope_k()?,
        };
        Self::new(Arc::new(membrane), diameter_um, cooling, props, model)?.with_liquidus_data(data)
    }

    /// Attach z_A and S_liq (for eq 9 in the summary).
    pub fn with_liquidus_data(mut self, data: LiquidusData) -> Result<Self, TensionError> {
        positive("dppc_mole_fraction", data.dppc_mole_fraction)?;
        positive("liquidus_slope_k", data.liquidus_slope_k)?;
        self.liquidus = Some(data);
        Ok(self)
    }

    /// The membrane model.
    pub fn membrane(&self) -> &dyn SolidFraction {
        &*self.membrane
    }
    /// Vesicle diameter (µm).
    pub fn diameter_um(&self) -> f64 {
        self.diameter_um
    }
    /// Cooling program.
    pub fn cooling(&self) -> &CoolingProgram {
        &self.cooling
    }
    /// Physical properties.
    pub fn properties(&self) -> &PhysicalProperties {
        &self.props
    }
    /// Model switches.
    pub fn model(&self) -> &ModelOptions {
        &self.model
    }
    /// z_A and S_liq, if attached.
    pub fn liquidus_data(&self) -> Option<LiquidusData> {
        self.liquidus
    }
    /// k'' of eq 6 at the start area (1/s).
    pub fn k_double_prime_per_s(&self) -> f64 {
        self.k0
    }
    /// Start temperature T0 (°C).
    pub fn start_temperature_c(&self) -> f64 {
        self.start_c
    }
    /// φs at the start temperature.
    pub fn start_solid_fraction(&self) -> f64 {
        self.phi0
    }
    /// A_eq(T)/A_eq(T0) (eq 1B).
    pub fn equilibrium_area(&self) -> &EquilibriumArea {
        &self.equilibrium
    }
    /// End of the cooling program (s).
    pub fn end_time_s(&self) -> f64 {
        self.cooling.end_time_s()
    }
    /// Times where the right-hand side is not smooth (liquidus entry, knots of the liquidus
    /// model, joints of the cooling program), including 0 and the end time, increasing.
    pub fn segment_times_s(&self) -> &[f64] {
        &self.segment_times
    }
    /// First time at which the membrane is in the two-phase region (0 if it starts there).
    pub fn liquidus_entry_time_s(&self) -> Option<f64> {
        self.entry_time
    }

    /// Areal strain at which the lysis model vents, and the residual strain.
    pub(crate) fn lysis_strains(&self) -> Option<(f64, f64)> {
        self.model.lysis.map(|l| {
            (
                l.lysis_tension_mn_per_m / self.props.area_modulus_mn_per_m,
                l.residual_tension_mn_per_m / self.props.area_modulus_mn_per_m,
            )
        })
    }

    /// k'' at time t given φs and ℓ (model switches applied).
    fn k_double_prime_at(&self, phi: f64, ell: f64) -> (f64, f64) {
        let mut k = self.k0;
        if let PermeabilityModel::Mixed { solid_um_per_s } = self.model.permeability {
            k *= 1.0 - phi + phi * solid_um_per_s / self.props.water_permeability_um_per_s;
        }
        match self.model.relaxation_area {
            RelaxationArea::Initial => (k, 0.0),
            RelaxationArea::Current => {
                let kc = k * (-ell).exp();
                (kc, -kc)
            }
        }
    }

    /// f(t, y) and its Jacobian; `fluid` marks a segment above the liquidus (φs ≡ 0 there, also
    /// at its end point on the liquidus).
    /// `piece_time_s` is a time inside the current segment: T(t) and dT/dt come from that
    /// segment's piece of the cooling program, also at its end point (a ramp → hold joint).
    pub(crate) fn rhs(
        &self,
        t: f64,
        y: [f64; 2],
        fluid: bool,
        piece_time_s: f64,
    ) -> Result<RhsEval, TensionError> {
        let (temp, rate, _) = self.cooling.evaluate_on_piece_of(t, piece_time_s);
        let kappa = if fluid {
            self.props.thermal_expansivity_fluid_per_c
        } else {
            effective_expansivity(&*self.membrane, self.equilibrium.area_expansion(), temp)?
        };
        let phi = if fluid || self.model.permeability == PermeabilityModel::Fluid {
            0.0
        } else {
            self.membrane.solid_area_fraction(temp)?
        };
        let (k, dk_dell) = self.k_double_prime_at(phi, y[1]);
        let u = y[0];
        let g = kappa * rate;
        Ok(RhsEval {
            f: [-k * u - (1.0 + u) * g, g],
            j_uu: -k - g,
            j_ul: -dk_dell * u,
        })
    }

    /// ℓ(t) = ln(A_eq(T(t))/A_eq(T0)) of eq 1B: closed form for κ_F = κ_S, quadrature otherwise.
    pub(crate) fn ln_equilibrium_area_at(&self, t: f64) -> Result<f64, TensionError> {
        self.equilibrium.ln_area(self.cooling.temperature_c(t))
    }
}
