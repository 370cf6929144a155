//! The paper's closed forms. Each function cites the equation it implements; the labels
//! are those of `euclidean-frustrated-ribbons.tex`.

#![warn(missing_docs)]

pub mod facets;
pub mod latex;
pub mod overcurvature;
// The reduction's fields are the paper's symbols, explained in its module docs.
#[allow(missing_docs)]
pub mod revolution;
pub mod timoshenko;
pub mod transitions;

pub use facets::{facet_angle_rad, predicted_sides};
pub use overcurvature::{overcurvature, overcurvature_at_thickness};
pub use timoshenko::{Bilayer, Ply};
