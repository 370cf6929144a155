//! Run time against error, measured: the solver is run over a ladder of mesh sizes and
//! Newton tolerances on a few reference ribbons, the converged value of lambda (eq. lambda)
//! or of the energy (eq. energy) is estimated by Richardson extrapolation, and each run's
//! error against that estimate is set beside its wall time (the Pareto front).
//!
//! - [`cases`]: the reference ribbons (the solver's reference half-rings, a faceted ring, a
//!   latex ribbon with kappa(r));
//! - [`richardson`]: three-mesh extrapolation with the observed order of convergence;
//! - [`ladder`]: the runs and their errors;
//! - [`report`]: the markdown table and the SVG plot (`docs/benchmarks.md`).

#![warn(missing_docs)]

pub mod cases;
pub mod ladder;
pub mod report;
pub mod richardson;
