//! ribbonfab: fabricate and predict MCP-frustrated ribbons.
//!
//! Two data flows, each one way:
//! - fabrication: [`spec`] -> plan ([`print::plan()`] or [`cut::plan()`]) -> paths -> emitters
//!   (G-code, SVG, DXF);
//! - prediction: [`spec`] -> reference tensors -> mesh -> solve -> measurements ([`shell`])
//!   -> report.
//!
//! The physics is in Siéfert, Levin & Sharon, "Euclidean frustrated ribbons"; equation labels
//! in the docs refer to that paper.

pub mod bench;
pub mod calibrate;
pub mod commands;
pub mod cut;
pub mod design;
pub mod error;
pub mod geom;
pub mod interrupt;
pub mod io;
pub mod numeric;
pub mod predict;
pub mod print;
pub mod profile;
pub mod report;
pub mod scene;
pub mod shell;
pub mod spec;
pub mod sweep;
pub mod theory;

pub use error::{Error, Result};
pub use spec::Spec;
