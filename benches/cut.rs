//! `cargo bench --bench cut`: time planning and rendering the four laser files, for the
//! bundled half ring and for a large ring at the finest pitch the kerf allows (the most
//! slits a spec can ask for on the generic laser's bed).
use ribbonfab::cut;
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;
use std::hint::black_box;
use std::time::Instant;

fn time(label: &str, spec: &Spec, reps: u32) {
    let profiles = ProfileSet::bundled();
    let plan = cut::plan(spec, &profiles).unwrap();
    let bytes: usize = cut::render_files(&plan).iter().map(|f| f.1.len()).sum();
    let t = Instant::now();
    for _ in 0..reps {
        let plan = cut::plan(black_box(spec), &profiles).unwrap();
        black_box(cut::render_files(&plan));
    }
    let per = t.elapsed().as_secs_f64() / reps as f64;
    println!(
        "{label}: {} slits, {bytes} bytes in 4 files, {:.3} ms per plan + render",
        plan.slit_count,
        per * 1e3
    );
}

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    let (example, _) = Spec::load(std::path::Path::new(&format!(
        "{root}/examples/latex-half-ring.toml"
    )))
    .unwrap();
    time("latex-half-ring", &example, 200);
    // r_min = 150 mm: the kerf limit (0.15 + 0.3) / 150 rad = 0.172 deg.
    let fine = Spec::parse(
        "[ribbon]\nmid_radius_mm = 160\nwidth_mm = 10\nclosed = true\nkappa_per_mm = 0.1\n[cut]\nr_min_mm = 150\nr_max_mm = 170\nstrip_pitch_deg = 0.172\n",
    )
    .unwrap();
    time("fine ring", &fine, 20);
}
