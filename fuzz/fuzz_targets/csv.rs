//! Fuzz the sweep CSV reader and what is built on its rows (the phase diagram, the
//! transition fits): any text gives rows or skips them, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let rows = ribbonfab::sweep::row::read_rows(text);
        let samples: Vec<_> = rows.iter().map(|r| r.phase_sample()).collect();
        let _ = ribbonfab::report::phase::phase_svg(&samples);
        let _ = ribbonfab::sweep::fit::slopes(&rows, 2.0);
        let _ = ribbonfab::sweep::fit::band(&rows);
    }
});
