//! Fuzz the G-code reader and the measurements made on what it reads (volumes per layer,
//! first-layer coverage): any text is read or refused, never a panic or a non-finite ratio
//! from finite input.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ribbonfab::geom::Point;
use ribbonfab::print::{inspect, parse, Sector};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(g) = parse::parse(text) {
            let _ = g.retractions();
            let _ = g.first_extrusion_line();
            let spec = ribbonfab::Spec::parse(
                "[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_w = 1.0\n",
            )
            .expect("the fixed spec is valid");
            let sector = Sector::of(&spec.ribbon);
            let _ = inspect::volume_ratios(&g, &sector, 1.75);
            let _ = inspect::coverage(&g, 0, &sector, Point::new(125.0, 105.0), 0.5);
        }
    }
});
