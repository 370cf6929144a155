//! Numerical building blocks with no physics in them: forward-mode dual numbers
//! ([`dual`]) and 3-vector helpers over any [`Scalar`] ([`vec3`]). A leaf: it imports
//! nothing from the rest of the crate.

#![warn(missing_docs)]

pub mod dual;
pub mod vec3;

pub use dual::{Dual1, Dual2, Scalar};
pub use vec3::{cross3, dot3, norm3, sub3, V3};
