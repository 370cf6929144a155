//! The one integration-test binary (one link of the heavy dependency stack); each route has
//! its own module.

mod common;
mod shell;
mod spec;
mod theory;
