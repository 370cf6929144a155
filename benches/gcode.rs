//! `cargo bench --bench gcode`: time G-code generation (plan + Hilbert + radial + emit) for
//! R = 60 mm, w = 10 mm, a half-ring, 0.15 + 4 x 0.05 mm layers. `benches/prusaslicer.py`
//! slices the same part with PrusaSlicer's CLI and Prusa's MK3S presets for comparison
//! (docs/making.md has both, measured together).

use ribbonfab::print;
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use std::time::Instant;

const SPEC: &str = r#"
[ribbon]
mid_radius_mm = 60.0
width_mm = 10.0
opening_deg = 180.0
kappa_per_mm = 0.157
[print]
printer = "prusa-mk3s"
material = "pla"
passive_layer_mm = 0.15
active_layer_mm = 0.05
active_layers = 4
"#;

fn main() {
    let spec = Spec::parse(SPEC).expect("bench spec");
    let profiles = ProfileSet::bundled();
    // Warm up once, then time repeated runs.
    let first = print::generate(&spec, &profiles).expect("generate");
    let runs = 20;
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        let p = print::generate(&spec, &profiles).expect("generate");
        std::hint::black_box(&p.gcode.text);
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "gcode R=60 w=10 half-ring 0.15 + 4 x 0.05: median {:.2} ms, min {:.2} ms, max {:.2} ms over {runs} runs ({} bytes, {} layers)",
        1e3 * times[runs / 2],
        1e3 * times[0],
        1e3 * times[runs - 1],
        first.gcode.text.len(),
        first.gcode.stats.layers
    );
}
