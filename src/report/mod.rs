//! Reports: SVG charts and shape views, and a self-contained HTML page that embeds them.

pub mod charts;
pub mod html;
pub mod phase;
pub mod plot;
pub mod shape;
