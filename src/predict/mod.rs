//! Predictions users act on: resolve a spec into a shell problem ([`resolve`]), solve it from
//! the initial states that can matter ([`solve`]), classify the regime of the result
//! ([`classify`]) beside the paper's analytic model ([`analytic`]), and report it
//! ([`record`]), after checking that it fits in memory ([`memory`]). Predictions are cached by a content hash of their inputs ([`cache`]).
#![warn(missing_docs)]

pub mod accuracy;
pub mod analytic;
pub(crate) mod cache;
pub mod classify;
pub mod memory;
pub mod record;
pub mod resolve;
pub mod solve;

pub use record::{Attempt, KappaRecord, Prediction, Record};
pub use resolve::{inputs, nucleation_candidates, Inputs};
pub use solve::predict;
