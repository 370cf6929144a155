//! Running a scene: compute exactly the outputs it asks for.
//!
//! Layout of the output folder:
//! - `gcode`: `<scene>.gcode` with every PLA ribbon on one bed when they share a print plan
//!   and fit, else one `<ribbon>.gcode` each;
//! - `cut`: `<ribbon>/strips.{svg,dxf}`, `<ribbon>/ribbon.{svg,dxf}`;
//! - `predict`: `<ribbon>/prediction.json`, `<ribbon>/<ribbon>.ply` and `.obj`;
//! - `report`: `<ribbon>/{shape,lambda,phase}.svg` and one `report.html`;
//! - `.cache/<hash>.json`: predictions by content hash of their inputs.

use super::{cache, Output, Scene};
use crate::commands::Context;
use crate::error::{Error, Result};
use crate::predict::run::{self as prun, Prediction};
use crate::print::{self, PlacedPart};
use crate::report::charts::{lambda_chart, phase_chart, revolution_curve, Point};
use crate::report::html::{page, Section};
use crate::report::shape::{shape_svg, ShapeView};
use crate::spec::Spec;
use crate::theory::revolution::Ribbon;
use std::path::{Path, PathBuf};

/// What a scene run did.
#[derive(Debug, Clone, Default)]
pub struct SceneReport {
    pub files: Vec<PathBuf>,
    pub solves_run: usize,
    pub solves_cached: usize,
    pub warnings: Vec<String>,
    pub summary: Vec<String>,
}

/// Run `scene`, writing into `dir`.
pub fn run(scene: &Scene, dir: &Path, ctx: &Context) -> Result<SceneReport> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut rep = SceneReport {
        warnings: scene.warnings.clone(),
        ..Default::default()
    };
    let profiles = |s: &Spec| ctx.profiles(s.source.as_deref().unwrap_or(&scene.source));
    if scene.wants(Output::Gcode) {
        gcode(scene, dir, &profiles, &mut rep)?;
    }
    if scene.wants(Output::Cut) {
        for s in scene.ribbons.iter().filter(|s| s.cut.is_some()) {
            let plan = crate::cut::plan(s, &profiles(s))?;
            rep.warnings
                .extend(plan.warnings.iter().map(|w| format!("{}: {w}", s.name)));
            let files: Vec<(PathBuf, Vec<u8>)> = crate::cut::render_files(&plan)
                .into_iter()
                .map(|(n, t)| (dir.join(&s.name).join(n), t.into_bytes()))
                .collect();
            crate::io::write_all_atomic(&files)?;
            rep.summary.push(format!(
                "{}: laser files (eps0 = {:.5}, delta = {:.3} mm)",
                s.name,
                plan.eps0(),
                plan.displacement_mm()
            ));
            rep.files.extend(files.into_iter().map(|(p, _)| p));
        }
    }
    if scene.wants(Output::Predict) || scene.wants(Output::Report) {
        let mut predictions = Vec::new();
        for s in &scene.ribbons {
            let (p, cached) = predict_cached(s, &profiles(s), dir, ctx, &mut rep.warnings)?;
            if cached {
                rep.solves_cached += 1;
            } else {
                rep.solves_run += 1;
            }
            let r = &p.record;
            rep.summary.push(format!(
                "{}: {} ({}), lambda {}, facets {}, {} triangles, {} iterations{}",
                s.name,
                r.regime,
                if r.converged {
                    "converged"
                } else {
                    r.stop.as_str()
                },
                r.overcurvature.map_or("-".into(), |l| format!("{l:.4}")),
                r.facets.map_or("-".into(), |n| n.to_string()),
                r.triangles,
                r.iterations,
                if cached { " (cached)" } else { "" }
            ));
            if scene.wants(Output::Predict) {
                let sub = dir.join(&s.name);
                let json = serde_json::to_string_pretty(&p.record)
                    .map_err(|e| Error::Solver(e.to_string()))?;
                let files = vec![
                    (sub.join("prediction.json"), (json + "\n").into_bytes()),
                    (
                        sub.join(format!("{}.ply", s.name)),
                        prun::ply(&p).into_bytes(),
                    ),
                    (
                        sub.join(format!("{}.obj", s.name)),
                        prun::obj(&p).into_bytes(),
                    ),
                ];
                crate::io::write_all_atomic(&files)?;
                rep.files.extend(files.into_iter().map(|(p, _)| p));
            }
            predictions.push((s, p));
        }
        if scene.wants(Output::Report) {
            report(scene, dir, &predictions, &mut rep)?;
        }
    }
    Ok(rep)
}

/// A prediction from the cache when its inputs are unchanged, else solved and stored.
pub fn predict_cached(
    spec: &Spec,
    profiles: &crate::profile::ProfileSet,
    dir: &Path,
    ctx: &Context,
    warnings: &mut Vec<String>,
) -> Result<(Prediction, bool)> {
    let (inputs, w) = prun::inputs(spec, profiles)?;
    warnings.extend(w.into_iter().map(|w| format!("{}: {w}", spec.name)));
    let key = prun::cache_key(&inputs);
    if let Some(text) = cache::load(dir, &key) {
        if let Ok(mut p) = serde_json::from_str::<Prediction>(&text) {
            p.record.name = spec.name.clone();
            return Ok((p, true));
        }
    }
    let p = crate::commands::progress::solve_with_bar(&inputs, ctx)?;
    let json = serde_json::to_string(&p).map_err(|e| Error::Solver(e.to_string()))?;
    cache::store(dir, &key, &json)?;
    Ok((p, false))
}

fn gcode(
    scene: &Scene,
    dir: &Path,
    profiles: &dyn Fn(&Spec) -> crate::profile::ProfileSet,
    rep: &mut SceneReport,
) -> Result<()> {
    let mut parts: Vec<(PlacedPart, print::Plan, &Spec)> = Vec::new();
    for s in scene.ribbons.iter().filter(|s| s.print.is_some()) {
        let (plan, w) = print::plan(s, &profiles(s))?;
        rep.warnings
            .extend(w.into_iter().map(|w| format!("{}: {w}", s.name)));
        parts.push((print::part(s, &plan), plan, s));
    }
    let same_plan = parts
        .windows(2)
        .all(|w| same_print_settings(&w[0].1, &w[1].1));
    if parts.len() > 1 && same_plan {
        let plan = &parts[0].1;
        if let Some(placed) = layout(&parts.iter().map(|p| p.0.clone()).collect::<Vec<_>>(), plan) {
            let out = print::gcode::emit(&placed, plan)?;
            let path = dir.join(format!("{}.gcode", scene.name));
            crate::io::write_atomic(&path, out.text.as_bytes())?;
            rep.summary.push(format!(
                "{}: {} ribbons on one bed, {:.0} mm of filament, about {}",
                path.display(),
                placed.len(),
                out.stats.filament_mm,
                print::gcode::duration(out.stats.time_s)
            ));
            rep.files.push(path);
            return Ok(());
        }
        rep.warnings.push(format!(
            "the {} PLA ribbons do not fit on one {} x {} mm bed: writing one G-code file each",
            parts.len(),
            plan.printer.bed_x_mm,
            plan.printer.bed_y_mm
        ));
    } else if parts.len() > 1 {
        rep.warnings.push(
            "the PLA ribbons use different print settings (layers, material or printer): writing one G-code file each".into(),
        );
    }
    for (part, plan, s) in &parts {
        let out = print::gcode::emit(std::slice::from_ref(part), plan)?;
        let path = dir.join(format!("{}.gcode", s.name));
        crate::io::write_atomic(&path, out.text.as_bytes())?;
        rep.summary.push(format!(
            "{}: G-code, kappa from layers {:.4} /mm",
            path.display(),
            plan.kappa_per_mm()
        ));
        rep.files.push(path);
    }
    Ok(())
}

fn same_print_settings(a: &print::Plan, b: &print::Plan) -> bool {
    a.printer == b.printer
        && a.material == b.material
        && a.passive_layer_mm == b.passive_layer_mm
        && a.active_layer_mm == b.active_layer_mm
        && a.active_layers == b.active_layers
}

/// Shelf packing of the parts' bounding boxes on the bed, 5 mm apart, centred as a block.
/// None when they do not fit.
pub fn layout(parts: &[PlacedPart], plan: &print::Plan) -> Option<Vec<PlacedPart>> {
    let gap = 5.0;
    let (bx, by) = (plan.printer.bed_x_mm, plan.printer.bed_y_mm);
    let boxes: Vec<[f64; 4]> = parts.iter().map(bbox).collect();
    let mut placed = Vec::new();
    let (mut x, mut y, mut row_h, mut width_used) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (p, b) in parts.iter().zip(&boxes) {
        let (w, h) = (b[2] - b[0], b[3] - b[1]);
        if x > 0.0 && x + w > bx - 2.0 * gap {
            x = 0.0;
            y += row_h + gap;
            row_h = 0.0;
        }
        if x + w > bx - 2.0 * gap || y + h > by - 2.0 * gap {
            return None;
        }
        placed.push((p.clone(), [x - b[0], y - b[1]]));
        width_used = width_used.max(x + w);
        x += w + gap;
        row_h = row_h.max(h);
    }
    let (ox, oy) = ((bx - width_used) / 2.0, (by - (y + row_h)) / 2.0);
    Some(
        placed
            .into_iter()
            .map(|(mut p, o)| {
                p.offset_mm = crate::geom::Point::new(o[0] + ox, o[1] + oy);
                p
            })
            .collect(),
    )
}

/// Bounding box of a part in its own frame: [xmin, ymin, xmax, ymax].
fn bbox(p: &PlacedPart) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for l in &p.layers {
        for s in &l.strokes {
            for q in &s.points {
                b[0] = b[0].min(q.x_mm);
                b[1] = b[1].min(q.y_mm);
                b[2] = b[2].max(q.x_mm);
                b[3] = b[3].max(q.y_mm);
            }
        }
    }
    b
}

fn report(
    scene: &Scene,
    dir: &Path,
    preds: &[(&Spec, Prediction)],
    rep: &mut SceneReport,
) -> Result<()> {
    let cal = crate::predict::analytic::CALIBRATION;
    let mut sections = Vec::new();
    let mut files = Vec::new();
    for (s, p) in preds {
        let r = &p.record;
        let point = Point {
            kappa_w: r.analytic.kappa_w,
            rtk2: r.analytic.rtk2,
            lambda: r.overcurvature,
            regime: Some(r.regime),
            label: s.name.clone(),
        };
        let shape = shape_svg(
            &ShapeView {
                positions_mm: &p.mesh.positions_mm,
                faces: &p.mesh.faces,
                face_value: &p.mesh.bending_density,
                value_label: "bending energy density t^2/3 E_B",
            },
            &format!("{}: actuated shape ({})", s.name, r.regime),
        );
        // The ribbon's own finite-thickness curve, up to the closed torus (an arc only).
        let curve = if s.ribbon.span.is_closed() {
            Vec::new()
        } else {
            let ribbon = Ribbon {
                mid_radius_mm: s.ribbon.mid_radius_mm,
                width_mm: s.ribbon.width_mm,
                thickness_mm: r.thickness_mm,
                poisson: r.poisson,
            };
            revolution_curve(&ribbon, 2.0 * std::f64::consts::PI, 48)
        };
        let lam = lambda_chart(std::slice::from_ref(&point), &curve);
        let phase = phase_chart(&cal, std::slice::from_ref(&point));
        let sub = dir.join(&s.name);
        for (n, t) in [
            ("shape.svg", &shape),
            ("lambda.svg", &lam),
            ("phase.svg", &phase),
        ] {
            files.push((sub.join(n), t.clone().into_bytes()));
        }
        let a = &r.analytic;
        let fmt_opt = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
        sections.push(Section {
            heading: s.name.clone(),
            rows: vec![
                (
                    "R, w, t (mm)".into(),
                    format!(
                        "{}, {}, {}",
                        s.ribbon.mid_radius_mm, s.ribbon.width_mm, r.thickness_mm
                    ),
                ),
                (
                    "kappa target / used at inner, mid, outer (1/mm)".into(),
                    format!(
                        "{:.4} / {:.4}, {:.4}, {:.4} ({} route, {:+.1}%)",
                        r.kappa.target_per_mm,
                        r.kappa.used_per_mm[0],
                        r.kappa.used_per_mm[1],
                        r.kappa.used_per_mm[2],
                        r.kappa.route,
                        100.0 * r.kappa.relative_to_target
                    ),
                ),
                (
                    "kappa w, R t kappa^2".into(),
                    format!("{:.4}, {:.4e}", a.kappa_w, a.rtk2),
                ),
                (
                    "regime: solver / analytic".into(),
                    format!("{} / {}", r.regime, a.regime),
                ),
                (
                    "analytic: faceted below t / toroidal above t (mm)".into(),
                    format!(
                        "{:.4} / {:.4}",
                        a.faceted_below_thickness_mm, a.toroidal_above_thickness_mm
                    ),
                ),
                (
                    "overcurvature lambda: solver / surface of revolution / eq. (lambda)".into(),
                    format!(
                        "{} / {} / {:.4}",
                        fmt_opt(r.overcurvature),
                        fmt_opt(a.lambda_revolution),
                        a.lambda
                    ),
                ),
                (
                    "facets: solver / eq. (theta) sides".into(),
                    format!(
                        "{} / {:.2} (theta_c = {:.2} deg)",
                        r.facets.map_or("-".into(), |n| n.to_string()),
                        a.sides,
                        a.theta_c_deg
                    ),
                ),
                (
                    "cross-section curvature (1/mm)".into(),
                    format!("{:.4}", r.cross_section_curvature_per_mm),
                ),
                (
                    "energy U: stretching / bending / total".into(),
                    format!(
                        "{:.4e} / {:.4e} / {:.4e}",
                        r.energy.stretching, r.energy.bending, r.energy.total
                    ),
                ),
                (
                    "solve".into(),
                    format!(
                        "{} triangles, {} iterations, |g|/|g0| = {:.1e}, {:.2} s, {}",
                        r.triangles, r.iterations, r.gradient_norm, r.wall_s, r.stop
                    ),
                ),
                (
                    "initial states tried".into(),
                    r.attempts
                        .iter()
                        .map(|t| format!("{} (U = {:.4e})", t.initial, t.energy_total))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
            ],
            figures: vec![shape, lam, phase],
            notes: vec![],
        });
    }
    let html = page(&format!("ribbonfab report: {}", scene.name), &sections);
    files.push((dir.join("report.html"), html.into_bytes()));
    crate::io::write_all_atomic(&files)?;
    rep.summary
        .push(format!("report: {}", dir.join("report.html").display()));
    rep.files.extend(files.into_iter().map(|(p, _)| p));
    Ok(())
}
