//! Solid strain energy summed over the solid facets (eq S6A, Surface Evolver `linear_elastic`).

use crate::error::{ElasticError, Result};
use crate::functional::{check_facets, check_len, finite, finite_block, Functional};
use crate::kernels::facet;
use crate::kernels::strain::{
    energy, energy_gradient, energy_hessian, StrainModuli, StrainReference,
};
use crate::pattern::{HessianSink, Stencils};

/// `Σ_{solid f} Y A₀,f/(2(1+ν)) (Tr C_f² + ν (Tr C_f)²/(1−ν))`, with the reference shapes fixed at
/// construction.
///
/// ```
/// use elastic::{Functional, StrainEnergy};
/// let reference = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
/// let s = StrainEnergy::from_reference_positions(1.0, 0.4, 3, &[[0, 1, 2]], &reference).unwrap();
/// assert_eq!(s.value(&reference).unwrap(), 0.0);
/// // stretch x by 2: C = diag(3/2, 0), E = A₀/(2·1.4)·(9/4 + (2/3)·9/4)
/// let x = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0];
/// assert!((s.value(&x).unwrap() - 0.5 / 2.8 * (2.25 + 1.5)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct StrainEnergy {
    young: f64,
    poisson: f64,
    moduli: StrainModuli,
    n_vertices: usize,
    facets: Vec<[u32; 3]>,
    reference: Vec<StrainReference>,
}

impl StrainEnergy {
    /// From per-facet references (form factors), one per facet in `facets`.
    pub fn new(
        young: f64,
        poisson: f64,
        n_vertices: usize,
        facets: &[[u32; 3]],
        reference: Vec<StrainReference>,
    ) -> Result<Self> {
        check_facets(facets, n_vertices)?;
        if reference.len() != facets.len() {
            return Err(ElasticError::Length {
                name: "strain references",
                len: reference.len(),
                expected: facets.len(),
            });
        }
        Ok(Self {
            young,
            poisson,
            moduli: StrainModuli::new(young, poisson)?,
            n_vertices,
            facets: facets.to_vec(),
            reference,
        })
    }

    /// With the unstrained shapes taken from `reference` positions (flat, `3 n_vertices`, e.g. the
    /// flat disc of the composite-vesicle generator).
    pub fn from_reference_positions(
        young: f64,
        poisson: f64,
        n_vertices: usize,
        facets: &[[u32; 3]],
        reference: &[f64],
    ) -> Result<Self> {
        check_facets(facets, n_vertices)?;
        check_len("reference positions", reference, n_vertices)?;
        let refs = facets
            .iter()
            .enumerate()
            .map(|(i, &f)| StrainReference::from_triangle(&facet::gather(reference, f), i))
            .collect::<Result<Vec<_>>>()?;
        Self::new(young, poisson, n_vertices, facets, refs)
    }

    /// 2D Young's modulus `Y`.
    pub fn young(&self) -> f64 {
        self.young
    }
    /// Poisson ratio `ν`.
    pub fn poisson(&self) -> f64 {
        self.poisson
    }
    /// The solid facets.
    pub fn facets(&self) -> &[[u32; 3]] {
        &self.facets
    }
    /// The reference shapes (form factors), one per facet.
    pub fn references(&self) -> &[StrainReference] {
        &self.reference
    }
    /// Strain energy of each solid facet, into `out` (length = number of solid facets).
    pub fn facet_energies(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        for ((f, r), o) in self.facets.iter().zip(&self.reference).zip(out.iter_mut()) {
            *o = energy(&facet::gather(x, *f), r, &self.moduli);
        }
        Ok(())
    }
}

impl Functional for StrainEnergy {
    fn name(&self) -> &str {
        "strain"
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        let v = self
            .facets
            .iter()
            .zip(&self.reference)
            .map(|(&f, r)| energy(&facet::gather(x, f), r, &self.moduli))
            .sum();
        finite("strain", v)
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        check_len("gradient", grad, self.n_vertices)?;
        let mut total = 0.0;
        for (&f, r) in self.facets.iter().zip(&self.reference) {
            let (e, g) = energy_gradient(&facet::gather(x, f), r, &self.moduli);
            total += e;
            facet::scatter(grad, f, &g, scale);
        }
        finite("strain", total)
    }
    fn stencils(&self, out: &mut Stencils) {
        for f in &self.facets {
            out.push(f);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        for (e, (&f, r)) in self.facets.iter().zip(&self.reference).enumerate() {
            if !sink.wants(e) {
                continue;
            }
            let h = energy_hessian(&facet::gather(x, f), r, &self.moduli);
            finite_block("strain", h.as_slice())?;
            sink.add(e, h.as_slice());
        }
        Ok(())
    }
}
