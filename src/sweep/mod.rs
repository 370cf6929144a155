//! Sweeps: a grid of ribbons solved in parallel, one CSV row per point as it finishes
//! (resumable), sharded across machines with `--shard K/N`, joined with `merge`, and the
//! phase diagram drawn from the rows. [`fit`] extracts the transition slopes.

#![warn(missing_docs)]

pub mod fit;
pub mod grid;
mod point;
pub mod row;
pub mod runner;

pub use grid::{Shard, Sweep, SweepPoint};
pub use point::{solve_point, solve_point_from, Warm};
pub use row::Row;
