//! Predictions users act on: the regime of a solved ribbon, beside the paper's analytic model.

pub mod accuracy;
pub mod analytic;
pub mod classify;
pub mod run;
