//! Reports: SVG charts and shape views, and a self-contained HTML page that embeds them.
#![warn(missing_docs)]

pub mod charts;
pub mod coverage;
pub mod html;
pub mod phase;
pub(crate) mod plot;
pub mod shape;
pub(crate) mod table;
