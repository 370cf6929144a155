//! Fuzz the sweep reader: any text gives a grid or a clean error; a grid that loads has a
//! path-safe name and points of finite, positive geometry.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(sweep) = ribbonfab::sweep::Sweep::parse(text, "fuzz-sweep.toml") {
            assert!(ribbonfab::io::check_name("name", &sweep.name).is_ok());
            for p in &sweep.points {
                assert!(p.width_mm > 0.0 && p.width_mm < 2.0 * p.mid_radius_mm);
                assert!(p.thickness_mm.is_finite() && p.thickness_mm > 0.0);
                assert!(p.kappa_per_mm.is_finite());
            }
        }
    }
});
