//! The one integration-test binary (one link of the heavy dependency stack); each route has
//! its own module.

mod accuracy;
mod active;
mod asbuilt;
mod asbuilt_cells;
mod asbuilt_latex;
mod calibrate;
mod classify;
mod common;
mod cut;
mod design;
mod firmware;
mod interrupt;
mod io;
mod memory;
mod predict;
mod print;
mod printers;
mod props;
mod report;
mod scene;
mod shell;
mod spec;
mod states;
mod stress;
mod sweep;
mod theory;
mod uncertainty;
mod warm;
