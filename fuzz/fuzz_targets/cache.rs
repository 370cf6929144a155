//! Fuzz the prediction cache reader: a file that is accepted must be safe to draw and
//! export from (PLY, OBJ, the shape picture), whatever bytes it held.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Some(p) = ribbonfab::predict::cache::parse(text) {
            let m = &p.mesh;
            let _ = ribbonfab::shell::export::ply(m, "fuzz");
            let _ = ribbonfab::shell::export::obj(m, "fuzz");
            let _ = ribbonfab::report::shape::shape_svg(
                &ribbonfab::report::shape::ShapeView {
                    positions_mm: &m.positions,
                    faces: &m.faces,
                    face_value: &m.bending_density,
                    value_label: "fuzz",
                },
                "fuzz",
            );
        }
    }
});
