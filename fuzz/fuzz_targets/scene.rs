//! Fuzz the scene reader: any text gives a scene or a clean error, and a scene that loads
//! keeps the invariants the rest of the run relies on (unique, path-safe ribbon names).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let path = std::path::Path::new("fuzz-scene.toml");
        if let Ok(scene) = ribbonfab::scene::Scene::parse(text, path) {
            assert!(!scene.ribbons.is_empty());
            for (k, s) in scene.ribbons.iter().enumerate() {
                assert!(ribbonfab::io::check_name("name", &s.name).is_ok());
                assert!(scene.ribbons[..k].iter().all(|o| o.name != s.name));
            }
        }
    }
});
