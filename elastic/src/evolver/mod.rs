//! Surface Evolver: the one driver every comparison and test uses, and the cross-check of our
//! energies and gradients with its quantities on identical meshes.
//!
//! * [`driver`]: [`Evolver::find`] (`$EVOLVER`, else `evolver-nox-d` on `PATH`), a [`Job`] (the
//!   datafile and command script written to a work directory), [`Evolver::run`] in batch mode
//!   with a CPU-time budget ([`process_cpu_seconds`]), the output captured in the directory's log;
//! * [`parse`]: the machine-readable lines our scripts print (`TAG value …`, `TAG id x y z`),
//!   Evolver's `print` output, warnings and `eigenprobe` counts;
//! * [`error`]: [`EvolverError`] (not found, spawn failed, timeout, non-finite output, a line not
//!   as expected);
//! * [`compare()`]: our bending (paper eq M3, SI eq S6B), strain (SI eq S6A), areas and volume
//!   next to Surface Evolver's `star_perp_sq_mean_curvature`, `linear_elastic`, `facet_area` and
//!   `facet_volume`, values and gradients ([`standard_report`] for `cargo xtask compare-evolver`).
//!
//! The driver works on text only (a datafile and a script in, the output out), so that any crate
//! of the workspace can use it whatever its mesh types.
//!
//! ```
//! use elastic::evolver::{parse, Evolver, Job};
//! let Ok(ev) = Evolver::find() else {
//!     return Ok(()); // not installed
//! };
//! let dir = std::env::temp_dir().join(format!("evolver-example-{}", std::process::id()));
//! let out = ev.run(&Job {
//!     dir: &dir,
//!     datafile: "vertices\n1 0 0 0\n2 1 0 0\n3 0 1 0\nedges\n1 1 2\n2 2 3\n3 3 1\nfaces\n1 1 2 3\n",
//!     script: "print total_area\nquit\n",
//!     cpu_budget: Some(std::time::Duration::from_secs(10)),
//! })?;
//! assert_eq!(parse::bare_numbers(&out.text), [0.5]);
//! std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), elastic::evolver::EvolverError>(())
//! ```

pub mod compare;
pub mod driver;
pub mod error;
pub mod parse;

pub use compare::{
    commands, compare, datafile, evolver_executable, standard_report, Comparison, ComparisonRow,
};
pub use driver::{process_cpu_seconds, Evolver, Finished, Job};
pub use error::EvolverError;
