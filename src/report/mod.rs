//! Reports: SVG charts and shape views, a binary glTF of the shape, and a self-contained HTML
//! page that embeds them with an interactive 3-D view.
#![warn(missing_docs)]

pub mod charts;
pub mod coverage;
pub mod gltf;
pub mod html;
pub mod number;
pub mod phase;
pub(crate) mod plot;
pub mod shape;
pub(crate) mod shape_lines;
pub(crate) mod table;
pub mod view3d;
