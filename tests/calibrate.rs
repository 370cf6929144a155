//! Calibration: the coupon bed read back (on the bed, layer heights, first-layer coverage,
//! volume per layer, coupons told apart by their teeth), and the strain fit on synthetic
//! coupons made by Timoshenko's formula plus noise (recovered within its standard errors, a
//! bad row named), through to a profile that `print` plans with.

use crate::common;
use ribbonfab::calibrate::{self, coupons, fit};
use ribbonfab::commands::{self, Context};
use ribbonfab::print::parse::{self, Move};
use ribbonfab::print::plan;
use ribbonfab::profile::ProfileSet;
use ribbonfab::spec::Spec;

const RASTER_MM: f64 = 0.1;

/// A bitmap of the points (pitch `RASTER_MM`) some bead of `moves` covers; a bead is the
/// capsule of half its `;WIDTH:` around its centre line.
struct Raster {
    x0: f64,
    y0: f64,
    nx: usize,
    ny: usize,
    hit: Vec<bool>,
}

impl Raster {
    fn of(moves: &[&Move], bounds: [f64; 4]) -> Raster {
        let nx = ((bounds[2] - bounds[0]) / RASTER_MM).ceil() as usize + 1;
        let ny = ((bounds[3] - bounds[1]) / RASTER_MM).ceil() as usize + 1;
        let mut r = Raster {
            x0: bounds[0],
            y0: bounds[1],
            nx,
            ny,
            hit: vec![false; nx * ny],
        };
        for m in moves {
            let half = 0.5 * m.width_mm.expect("every bead has a ;WIDTH:");
            let (a, b) = ((m.from[0], m.from[1]), (m.to[0], m.to[1]));
            let idx = |v: f64, lo: f64, n: usize| ((v - lo) / RASTER_MM).clamp(0.0, (n - 1) as f64);
            let i0 = idx(a.0.min(b.0) - half, r.x0, nx).floor() as usize;
            let i1 = idx(a.0.max(b.0) + half, r.x0, nx).ceil() as usize;
            let j0 = idx(a.1.min(b.1) - half, r.y0, ny).floor() as usize;
            let j1 = idx(a.1.max(b.1) + half, r.y0, ny).ceil() as usize;
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let p = r.at(i, j);
                    if distance(p, a, b) <= half {
                        r.hit[j * nx + i] = true;
                    }
                }
            }
        }
        r
    }
    fn at(&self, i: usize, j: usize) -> (f64, f64) {
        (
            self.x0 + i as f64 * RASTER_MM,
            self.y0 + j as f64 * RASTER_MM,
        )
    }
    fn covered(&self, x: f64, y: f64) -> bool {
        let i = ((x - self.x0) / RASTER_MM).round();
        let j = ((y - self.y0) / RASTER_MM).round();
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.ny {
            return false;
        }
        self.hit[j as usize * self.nx + i as usize]
    }
}

fn distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

fn bed() -> calibrate::CouponPrint {
    calibrate::generate(&calibrate::Options::default(), &ProfileSet::bundled()).unwrap()
}

#[test]
fn coupons_are_on_the_bed_at_the_planned_layer_heights() {
    let cp = bed();
    let g = parse::parse(&cp.gcode.text).unwrap();
    let p = &cp.plan.printer;
    let o = calibrate::Options::default();
    assert_eq!(g.layers.len(), 1 + o.max_layers as usize);
    for (k, l) in g.layers.iter().enumerate() {
        let (h, z) = if k == 0 {
            (0.15, 0.15)
        } else {
            (0.05, 0.15 + 0.05 * k as f64)
        };
        assert!(
            (l.height_mm - h).abs() < 1e-9 && (l.z_mm - z).abs() < 1e-9,
            "layer {k}: {l:?}"
        );
        // Every bead of the layer is laid at its declared height.
        for m in g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
        {
            assert!(
                (m.to[2] - z).abs() < 1e-6,
                "line {}: z {} in layer {k}",
                m.line,
                m.to[2]
            );
        }
    }
    for m in g
        .moves
        .iter()
        .filter(|m| m.layer.is_some() && m.is_extrusion())
    {
        for q in [m.from, m.to] {
            assert!(
                (0.0..=p.bed_x_mm).contains(&q[0]) && (0.0..=p.bed_y_mm).contains(&q[1]),
                "line {} at {q:?} is off the bed",
                m.line
            );
        }
    }
    assert_eq!(cp.coupons.len(), (o.max_layers * o.copies) as usize);
}

#[test]
fn coupon_layers_cover_and_lay_area_times_height() {
    let cp = bed();
    let plan = &cp.plan;
    let g = parse::parse(&cp.gcode.text).unwrap();
    let fa = 0.25 * std::f64::consts::PI * plan.printer.filament_diameter_mm.powi(2);
    let s0 = plan.spacing_mm(plan.passive_layer_mm);
    for (k, l) in g.layers.iter().enumerate() {
        let volume: f64 = g
            .moves
            .iter()
            .filter(|m| m.layer == Some(k) && m.is_extrusion())
            .map(|m| m.e_mm * fa)
            .sum();
        let area: f64 = if k == 0 {
            cp.coupons.iter().map(|c| c.passive_area_mm2(s0)).sum()
        } else {
            cp.coupons
                .iter()
                .filter(|c| c.active_layers as usize >= k)
                .map(|c| {
                    let r = c.active_rect_mm(plan.active_inset_mm, plan.extrusion_width_mm);
                    (r[2] - r[0]) * (r[3] - r[1])
                })
                .sum()
        };
        let ratio = volume / (area * l.height_mm);
        assert!(
            (ratio - 1.0).abs() < 1e-3,
            "layer {k}: volume / (area x h) = {ratio}"
        );
    }
    // First layer: each coupon's body and teeth at a 0.1 mm raster.
    let first: Vec<&Move> = g
        .moves
        .iter()
        .filter(|m| m.layer == Some(0) && m.is_extrusion())
        .collect();
    let r = Raster::of(
        &first,
        [0.0, 0.0, plan.printer.bed_x_mm, plan.printer.bed_y_mm],
    );
    for c in &cp.coupons {
        let o = c.origin_mm;
        let mut rects = vec![[o.x_mm, o.y_mm, o.x_mm + c.length_mm, o.y_mm + c.width_mm]];
        rects.extend(c.teeth_mm(s0));
        let (mut all, mut hit) = (0usize, 0usize);
        for t in rects {
            let (nx, ny) = (
                ((t[2] - t[0]) / RASTER_MM) as usize,
                ((t[3] - t[1]) / RASTER_MM) as usize,
            );
            for j in 0..ny {
                for i in 0..nx {
                    let (x, y) = (
                        t[0] + (i as f64 + 0.5) * RASTER_MM,
                        t[1] + (j as f64 + 0.5) * RASTER_MM,
                    );
                    all += 1;
                    hit += r.covered(x, y) as usize;
                }
            }
        }
        let cov = hit as f64 / all as f64;
        assert!(
            cov >= 0.97,
            "coupon {}: first layer covers {:.1}%",
            c.id,
            100.0 * cov
        );
    }
}

#[test]
fn coupons_are_told_apart_by_their_teeth() {
    let cp = bed();
    let g = parse::parse(&cp.gcode.text).unwrap();
    let first: Vec<&Move> = g
        .moves
        .iter()
        .filter(|m| m.layer == Some(0) && m.is_extrusion())
        .collect();
    let p = &cp.plan.printer;
    let r = Raster::of(&first, [0.0, 0.0, p.bed_x_mm, p.bed_y_mm]);
    // Strips: runs of raster rows with any bead, read from the file alone.
    let row_has = |j: usize| (0..r.nx).any(|i| r.hit[j * r.nx + i]);
    let mut bands = Vec::new();
    let mut j = 0;
    while j < r.ny {
        if row_has(j) {
            let start = j;
            while j < r.ny && row_has(j) {
                j += 1;
            }
            bands.push((start, j - 1));
        }
        j += 1;
    }
    assert_eq!(bands.len(), cp.coupons.len(), "one strip per coupon");
    let n_max = calibrate::Options::default().max_layers as usize;
    for (k, &(_, top)) in bands.iter().enumerate() {
        // Count the teeth along a row half a tooth below the strip's top edge.
        let jj = top - 6;
        let mut teeth = 0;
        let mut inside = false;
        for i in 0..r.nx {
            let h = r.hit[jj * r.nx + i];
            if h && !inside {
                teeth += 1;
            }
            inside = h;
        }
        assert_eq!(teeth, k + 1, "strip {} from the front", k + 1);
        // The strip with k + 1 teeth carries (k % N) + 1 active layers.
        let (_, y_top) = r.at(0, top);
        let y_bottom = y_top - 7.0;
        let layers = (1..g.layers.len())
            .filter(|&l| {
                g.moves.iter().any(|m| {
                    m.layer == Some(l) && m.is_extrusion() && (y_bottom..y_top).contains(&m.to[1])
                })
            })
            .count();
        assert_eq!(layers, k % n_max + 1, "strip with {} teeth", k + 1);
    }
}

#[test]
fn coupon_gcode_is_deterministic() {
    assert_eq!(bed().gcode.text, bed().gcode.text);
}

/// Standard normal draws from a fixed linear congruential generator (Box-Muller).
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

const TRUE_PASSIVE: f64 = -0.04;
const TRUE_ACTIVE: f64 = -0.18;

/// A filled-in measuring table for 1..6 active layers x 2, measured from Timoshenko's
/// curvature and the mid-thickness strain with 2% scatter on the radius and 0.2 mm on the
/// length; `lengths` adds the length after the bath.
fn measured_csv(seed: u64, lengths: bool) -> String {
    let mut noise = Noise(seed);
    let mut out = format!("# synthetic\n{}\n", fit::HEADER);
    let (tp, ha, l) = (0.15, 0.05, 40.0);
    for id in 1..=12u32 {
        let n = (id - 1) % 6 + 1;
        let ta = n as f64 * ha;
        let h = tp + ta;
        let kappa = plan::bilayer_kappa_per_mm(tp, TRUE_PASSIVE, ta, TRUE_ACTIVE);
        let radius = (1.0 / kappa - 0.5 * h) * (1.0 + 0.02 * noise.normal());
        let mid = (tp * TRUE_PASSIVE + ta * TRUE_ACTIVE) / h;
        let convex = l * (1.0 + mid + 0.5 * h * kappa) + 0.2 * noise.normal();
        let after = if lengths {
            format!("{convex:.3}")
        } else {
            String::new()
        };
        out.push_str(&format!("{id},{n},{tp},{ha},{l},{radius:.3},,,{after},\n"));
    }
    out
}

#[test]
fn fit_recovers_the_strains_within_their_standard_errors() {
    let trials = 100u64;
    let (mut within1, mut within2, mut far) = ([0usize; 2], [0usize; 2], 0usize);
    for seed in 0..trials {
        let rows = fit::read_csv(&measured_csv(seed, true), "synthetic.csv").unwrap();
        assert_eq!(rows.len(), 12);
        let f = fit::fit(&rows, -0.05).unwrap();
        let se_p = f
            .passive_strain_se
            .expect("lengths measured: the passive strain is fitted");
        assert!(
            se_p < 0.01 && f.active_strain_se < 0.01,
            "seed {seed}: {f:?}"
        );
        let t = [
            (f.passive_strain - TRUE_PASSIVE) / se_p,
            (f.active_strain - TRUE_ACTIVE) / f.active_strain_se,
        ];
        for k in 0..2 {
            within1[k] += (t[k].abs() <= 1.0) as usize;
            within2[k] += (t[k].abs() <= 2.0) as usize;
        }
        far += t.iter().any(|v| v.abs() > 4.5) as usize;
    }
    // One standard error holds about 68% of the estimates and two about 95% (a little less
    // with a dozen rows per kind of measurement): the errors are neither too small nor too
    // large, and an estimate beyond 4.5 of them is rare.
    for (k, what) in ["passive", "active"].iter().enumerate() {
        let (s1, s2) = (
            within1[k] as f64 / trials as f64,
            within2[k] as f64 / trials as f64,
        );
        assert!(
            (0.5..=0.85).contains(&s1),
            "{what}: {s1} within one standard error"
        );
        assert!(s2 >= 0.85, "{what}: {s2} within two standard errors");
    }
    assert!(
        far <= 2,
        "{far} of {trials} fits beyond 4.5 standard errors"
    );
}

#[test]
fn fit_from_radii_alone_keeps_the_base_passive_strain() {
    let rows = fit::read_csv(&measured_csv(7, false), "synthetic.csv").unwrap();
    let f = fit::fit(&rows, TRUE_PASSIVE).unwrap();
    assert_eq!(f.passive_strain_se, None);
    assert_eq!(f.passive_strain, TRUE_PASSIVE);
    let d = (f.active_strain - TRUE_ACTIVE) / f.active_strain_se;
    assert!(d.abs() < 4.0, "{f:?}");
    // The radius pins the mismatch to about its 2% scatter over sqrt(12) coupons.
    assert!(f.active_strain_se < 0.003, "{f:?}");
}

#[test]
fn a_bad_row_is_named_and_left_out() {
    let text = measured_csv(3, true);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Line 7 holds coupon 5: double its radius.
    let cells: Vec<String> = lines[6].split(',').map(String::from).collect();
    let r: f64 = cells[5].parse().unwrap();
    let mut bad = cells.clone();
    bad[5] = format!("{:.3}", 2.0 * r);
    lines[6] = bad.join(",");
    let rows = fit::read_csv(&lines.join("\n"), "bad.csv").unwrap();
    let f = fit::fit(&rows, -0.05).unwrap();
    assert_eq!(f.rejected.len(), 1, "{:?}", f.rejected);
    assert!(
        f.rejected[0].starts_with("line 7 (coupon 5"),
        "{}",
        f.rejected[0]
    );
    assert_eq!(f.rows.len(), 11);
    let d = (f.active_strain - TRUE_ACTIVE) / f.active_strain_se;
    assert!(d.abs() < 4.0, "{f:?}");
}

#[test]
fn a_bad_cell_names_its_line_and_column() {
    let text = measured_csv(1, true).replacen(",40,", ",forty,", 1);
    let e = fit::read_csv(&text, "m.csv").unwrap_err().to_string();
    assert!(
        e.contains("m.csv line 3, length_mm") && e.contains("forty"),
        "{e}"
    );
}

#[test]
fn the_fitted_profile_prints_and_predicts_like_any_other() {
    let dir = common::tempdir("calibrate-fit");
    let csv = dir.join("measuring.csv");
    std::fs::write(&csv, measured_csv(11, true)).unwrap();
    let out = dir.join("profiles/materials/my-pla.toml");
    let ctx = Context::default();
    let done = commands::calibrate::fit(&csv, "pla", &out, &ctx).unwrap();
    assert!(
        done.summary[0].starts_with("fitted 12 coupons"),
        "{:?}",
        done.summary
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# my-pla: calibrated from"), "{text}");
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    let m = profiles.material("my-pla").unwrap();
    let rows = fit::read_csv(&measured_csv(11, true), "x").unwrap();
    let f = fit::fit(&rows, -0.05).unwrap();
    assert!((m.active_strain.unwrap() - f.active_strain).abs() < 1e-5);
    assert!((m.active_strain_se.unwrap() - f.active_strain_se).abs() < 1e-5);
    assert_eq!(
        m.nozzle_temp_c,
        Some(200.0),
        "the rest comes from the base profile"
    );
    // A ribbon printed with it takes its strains and so its curvature.
    let spec = Spec::parse(
        "[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\n\
         [print]\nprinter = \"prusa-mk3s\"\nmaterial = \"my-pla\"\npassive_layer_mm = 0.15\nactive_layer_mm = 0.05\n",
    )
    .unwrap();
    let (p, _) = plan::plan(&spec, &profiles).unwrap();
    assert_eq!(p.active_strain, m.active_strain.unwrap());
    let k = plan::bilayer_kappa_per_mm(
        0.15,
        m.passive_strain.unwrap(),
        p.active_layers as f64 * 0.05,
        p.active_strain,
    );
    assert!((p.kappa_per_mm() - k).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_measuring_table_reads_back_and_names_every_coupon() {
    let cp = bed();
    let csv = coupons::measuring_csv(&cp);
    // Nothing measured yet: no rows to fit, but the table parses.
    assert!(fit::read_csv(&csv, "measuring.csv").unwrap().is_empty());
    let data: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert_eq!(data.len(), cp.coupons.len());
    for (c, line) in cp.coupons.iter().zip(&data) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0].parse::<u32>().unwrap(), c.id);
        assert_eq!(cells[1].parse::<u32>().unwrap(), c.active_layers);
        // The nominal radius is Timoshenko's for the profile's strains.
        let r: f64 = cells[9].parse().unwrap();
        let k = coupons::nominal_kappa_per_mm(c, &cp.plan);
        let h = 0.15 + c.active_layers as f64 * 0.05;
        let concave = 1.0 / k - 0.5 * h;
        assert!(
            (r - concave).abs() <= 0.05 + 1e-9,
            "coupon {}: {r} vs {concave}",
            c.id
        );
    }
}

/// The latex coupons' true gain over Timoshenko's, and Timoshenko's for two bundled latex
/// sheets of 0.25 mm (m = n = 1: `6 x 4 / (0.5 x 16)` = 3 /mm).
const TRUE_FACTOR: f64 = 0.8;
const LATEX_TIMOSHENKO: f64 = 3.0;
const LATEX_H: f64 = 0.5;

/// A latex measuring table: ten coupons stretched by 2..20%, their concave radius from
/// `kappa = factor x 3 /mm x e` with 3% scatter; coupon 4 by chord and sagitta.
fn latex_csv(seed: u64) -> String {
    let mut noise = Noise(seed);
    let mut out = format!("# synthetic latex coupons\n{}\n", calibrate::gain::HEADER);
    for id in 1..=10u32 {
        let e = 0.02 * id as f64;
        let kappa = TRUE_FACTOR * LATEX_TIMOSHENKO * e;
        let r = (1.0 / kappa - 0.5 * LATEX_H) * (1.0 + 0.03 * noise.normal());
        if id == 4 {
            // A chord over 120 degrees of the arc, and its sagitta.
            let (c, s) = (
                2.0 * r * (60f64).to_radians().sin(),
                r * (1.0 - 60f64.to_radians().cos()),
            );
            out.push_str(&format!("{id},{e:.2},,{c:.3},{s:.3}\n"));
        } else {
            out.push_str(&format!("{id},{e:.2},{r:.3},,\n"));
        }
    }
    out
}

#[test]
fn latex_gain_fit_recovers_the_gain_within_its_standard_error() {
    let trials = 100u64;
    let (mut within1, mut within2, mut rejected) = (0usize, 0usize, 0usize);
    for seed in 0..trials {
        let rows = calibrate::gain::read_csv(&latex_csv(seed), "latex.csv", LATEX_H).unwrap();
        assert_eq!(rows.len(), 10);
        let f = calibrate::gain::fit(&rows, LATEX_TIMOSHENKO).unwrap();
        rejected += f.rejected.len();
        // 3% on each radius over ten coupons: about 1% on the gain.
        assert!(f.factor_se() < 0.02, "seed {seed}: {f:?}");
        let t = (f.factor() - TRUE_FACTOR) / f.factor_se();
        within1 += (t.abs() <= 1.0) as usize;
        within2 += (t.abs() <= 2.0) as usize;
    }
    let (s1, s2) = (
        within1 as f64 / trials as f64,
        within2 as f64 / trials as f64,
    );
    assert!((0.5..=0.85).contains(&s1), "{s1} within one standard error");
    assert!(s2 >= 0.85, "{s2} within two standard errors");
    // A good coupon lies beyond 4 standard deviations of the other nine (Student's t with 8
    // degrees of freedom) with probability 0.004, so about 4 of these 100 tables of ten lose
    // one; many more would mean the rule rejects good rows.
    assert!(
        rejected <= 10,
        "{rejected} good coupons left out in {trials} tables"
    );
}

#[test]
fn a_bad_latex_coupon_is_named_and_left_out() {
    let text = latex_csv(5);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Line 9 holds coupon 7 (stretched by 14%): halve its radius.
    let mut cells: Vec<String> = lines[8].split(',').map(String::from).collect();
    let r: f64 = cells[2].parse().unwrap();
    cells[2] = format!("{:.3}", 0.5 * r);
    lines[8] = cells.join(",");
    let rows = calibrate::gain::read_csv(&lines.join("\n"), "bad.csv", LATEX_H).unwrap();
    let f = calibrate::gain::fit(&rows, LATEX_TIMOSHENKO).unwrap();
    assert_eq!(f.rejected.len(), 1, "{:?}", f.rejected);
    assert!(
        f.rejected[0].starts_with("line 9 (coupon 7, pre-stretch 0.14"),
        "{}",
        f.rejected[0]
    );
    assert_eq!(f.rows.len(), 9);
    assert!(
        ((f.factor() - TRUE_FACTOR) / f.factor_se()).abs() < 4.0,
        "{f:?}"
    );
    // A stretch written in percent is refused, naming its cell.
    let e = calibrate::gain::read_csv(&text.replacen("\n3,0.06", "\n3,15", 1), "p.csv", LATEX_H)
        .unwrap_err()
        .to_string();
    assert!(e.contains("p.csv line 5, pre_stretch"), "{e}");
    // So is a stretch that is not a positive strain.
    let e = calibrate::gain::read_csv(&text.replacen("\n3,0.06", "\n3,-0.06", 1), "n.csv", LATEX_H)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("n.csv line 5, pre_stretch") && e.contains("-0.06") && e.contains("strain"),
        "{e}"
    );
}

#[test]
fn the_fitted_latex_profile_sets_the_cut_pre_stretch() {
    let dir = common::tempdir("calibrate-latex");
    let csv = dir.join("latex.csv");
    std::fs::write(&csv, latex_csv(2)).unwrap();
    let out = dir.join("profiles/materials/my-latex.toml");
    let done = commands::calibrate::fit(&csv, "latex", &out, &Context::default()).unwrap();
    assert!(
        done.summary[0].starts_with("fitted 10 latex coupons"),
        "{:?}",
        done.summary
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("# my-latex: calibrated from"), "{text}");
    let profiles = ProfileSet::new(Some(&dir.join("profiles")), None);
    let m = profiles.material("my-latex").unwrap();
    let rows = calibrate::gain::read_csv(&latex_csv(2), "x", LATEX_H).unwrap();
    let f = calibrate::gain::fit(&rows, LATEX_TIMOSHENKO).unwrap();
    let factor = m.curvature_gain_factor.unwrap();
    assert!((factor - f.factor()).abs() < 1e-5);
    assert!((m.curvature_gain_factor_se.unwrap() - f.factor_se()).abs() < 1e-5);
    assert_eq!(
        m.max_strain,
        Some(1.0),
        "the rest comes from the base profile"
    );
    // A ribbon cut with it as the stretched sheet: the pre-stretch is the target kappa over
    // the measured gain, and the curvature the solver is given is the target at R.
    let spec_for = |active: &str| {
        Spec::parse(&format!(
            "[ribbon]\nmid_radius_mm = 60.0\nwidth_mm = 10.0\nopening_deg = 180.0\nkappa_per_mm = 0.157\n\
             [cut]\nlaser = \"generic\"\nactive = \"{active}\"\npassive = \"latex\"\nr_min_mm = 50.0\nr_max_mm = 70.0\n"
        ))
        .unwrap()
    };
    let calibrated = ribbonfab::cut::plan(&spec_for("my-latex"), &profiles).unwrap();
    let nominal = ribbonfab::cut::plan(&spec_for("latex"), &profiles).unwrap();
    assert!((calibrated.eps0() * factor / nominal.eps0() - 1.0).abs() < 1e-12);
    let k = ribbonfab::cut::latex_curvature(&spec_for("my-latex"), &profiles).unwrap();
    assert!((k.kappa_per_mm(60.0) / 0.157 - 1.0).abs() < 1e-12);
    assert!((k.gain_per_mm / (factor * LATEX_TIMOSHENKO) - 1.0).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&dir);
}
