//! Predictions users act on: resolve a spec into a shell problem ([`resolve`]; a mesh too
//! coarse for the ribbon is refused, [`coarse`]), check that its solve fits in memory
//! ([`memory`]), solve it from the initial states that can matter ([`solve`]), classify the
//! regime of each result ([`classify`]) beside the paper's analytic model ([`analytic`]), list the
//! distinct states ([`states`]), re-solve the close ones on a finer mesh before ranking them
//! ([`rank`]), and report them ([`record`]). Predictions are cached by a
//! content hash of their inputs ([`cache`]).
#![warn(missing_docs)]

pub mod accuracy;
pub mod analytic;
pub mod asbuilt;
pub mod cache;
pub mod classify;
pub(crate) mod coarse;
pub mod memory;
pub mod rank;
pub mod record;
pub(crate) mod regrade;
pub mod resolve;
pub mod solve;
pub mod states;
pub mod uncertainty;

pub use record::{Attempt, KappaRecord, Prediction, Record, ShapeMeasures};
pub use resolve::{inputs, nucleation_candidates, Inputs};
pub use solve::predict;
pub use states::State;
