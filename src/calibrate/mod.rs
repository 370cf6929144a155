//! Calibration: print coupons whose curvature measures the material's shrink strains, and fit
//! those strains back from what was measured after the bath.
//!
//! [`coupons`] lays out and emits the coupon bed ([`crate::print::coupon`]), [`sheet`] draws
//! the 1:1 measuring sheet, [`fit`] turns the filled-in measuring table into strains with
//! standard errors by Timoshenko's formula ([`crate::theory::timoshenko`]), and [`profile`]
//! writes them as a new material profile. For the latex route, [`gain`] fits the curvature
//! per unit pre-stretch of stretched-and-glued coupons, written as a sheet profile.
#![warn(missing_docs)]

pub mod coupons;
pub mod fit;
pub mod gain;
pub mod profile;
pub mod sheet;

pub use coupons::{generate, CouponPrint, Options};
pub use fit::{Fit, Row};
