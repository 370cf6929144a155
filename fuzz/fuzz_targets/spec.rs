//! Fuzz the spec parser and validator: any input must give a spec or a clean error, and a
//! spec that validates must satisfy the validator's own invariants.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(spec) = ribbonfab::Spec::parse(text) {
            let r = &spec.ribbon;
            assert!(r.width_mm > 0.0 && r.width_mm < 2.0 * r.mid_radius_mm);
            assert!(r.kappa_per_mm.is_finite() && r.kappa_per_mm > 0.0);
        }
    }
});
