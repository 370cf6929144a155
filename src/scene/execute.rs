//! Executing a scene: compute exactly the outputs it asks for.
//!
//! Layout of the output folder:
//! - `gcode`: `<scene>.gcode` with every PLA ribbon on one bed when they share a print plan
//!   and fit, else one `<ribbon>.gcode` each;
//! - `cut`: `<ribbon>/strips.{svg,dxf}`, `<ribbon>/ribbon.{svg,dxf}`;
//! - `predict`: `<ribbon>/prediction.json`, `<ribbon>/<ribbon>.ply`, `.obj` and `.glb`;
//! - `report`: `<ribbon>/{shape,lambda,phase}.svg` (no `lambda.svg` for a closed ring) and
//!   one `report.html` with an interactive 3-D view per ribbon;
//! - `.cache/<hash>.json`: predictions by content hash of their inputs.

use super::{Output, Scene};
use crate::error::{Error, Result};
use crate::predict::{self, cache, record, Inputs, Prediction};
use crate::print::{self, bed, PlacedPart};
use crate::profile::ProfileSet;
use crate::report::charts::{
    lambda_chart_with_ranges, phase_chart_with_ranges, revolution_curve, Point, Range,
};
use crate::report::html::{page_with_views, Section};
use crate::report::shape::{shape_svg_with, Reference, ShapeView};
use crate::report::table;
use crate::report::view3d::{BENDING_LABEL, STRETCHING_LABEL};
use crate::spec::Spec;
use crate::theory::revolution::Ribbon;
use std::path::{Path, PathBuf};

/// How a scene runs its solves: the CLI shows progress, a test or a pipe does not. A
/// ribbon's nominal solve and its strain range's ends run at once, so a solver is shared
/// between threads.
pub trait Solver: Sync {
    /// Solve one prediction.
    fn solve(&self, inputs: &Inputs) -> Result<Prediction>;
}

/// Solves without reporting progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Solver for Silent {
    fn solve(&self, inputs: &Inputs) -> Result<Prediction> {
        predict::predict(inputs, None)
    }
}

/// What a scene needs from its caller.
#[derive(Clone, Copy)]
pub struct Options<'a> {
    /// Folder searched first for printer, material and laser profiles (`--profiles`).
    pub profiles_dir: Option<&'a Path>,
    /// Runs the solves.
    pub solver: &'a dyn Solver,
}

impl Default for Options<'_> {
    fn default() -> Self {
        Options {
            profiles_dir: None,
            solver: &Silent,
        }
    }
}

/// What a scene run did.
#[derive(Debug, Clone, Default)]
pub struct SceneReport {
    /// Every file written.
    pub files: Vec<PathBuf>,
    /// Predictions solved in this run.
    pub solves_run: usize,
    /// Predictions taken from the cache.
    pub solves_cached: usize,
    /// Remarks for the user, each naming its ribbon.
    pub warnings: Vec<String>,
    /// One line per output.
    pub summary: Vec<String>,
}

/// Execute `scene`, writing into `dir`.
pub fn execute(scene: &Scene, dir: &Path, opts: &Options) -> Result<SceneReport> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    // Every folder the scene writes into is checked before any work: a ribbon's folder or the
    // cache that is a link out of `dir` is refused, not written through.
    for sub in scene
        .ribbons
        .iter()
        .map(|s| s.name.as_str())
        .chain([".cache"])
    {
        crate::io::inside(dir, &Path::new(sub).join("-"))?;
        crate::io::remove_stale_temps(&dir.join(sub));
    }
    crate::io::remove_stale_temps(dir);
    let mut rep = SceneReport {
        warnings: scene.warnings.clone(),
        ..Default::default()
    };
    let profiles = |s: &Spec| {
        ProfileSet::new(
            opts.profiles_dir,
            Some(s.source.as_deref().unwrap_or(&scene.source)),
        )
    };
    if scene.wants(Output::Gcode) {
        gcode(scene, dir, &profiles, &mut rep)?;
    }
    if scene.wants(Output::Cut) {
        for s in scene.ribbons.iter().filter(|s| s.cut.is_some()) {
            laser_files(s, &profiles(s), dir, &mut rep)?;
        }
    }
    if scene.wants(Output::Predict) || scene.wants(Output::Report) {
        let mut predictions = Vec::new();
        for s in &scene.ribbons {
            let p = prediction(s, &profiles(s), dir, opts.solver, &mut rep)?;
            if scene.wants(Output::Predict) {
                write_prediction(s, &p, dir, &mut rep)?;
                if s.solver.as_built {
                    as_built(s, &profiles(s), dir, opts.solver, &p, &mut rep)?;
                }
            }
            predictions.push((s, p));
        }
        if scene.wants(Output::Report) {
            report(scene, dir, &predictions, &mut rep)?;
        }
    }
    Ok(rep)
}

/// One ribbon's four laser files and their two previews.
fn laser_files(s: &Spec, profiles: &ProfileSet, dir: &Path, rep: &mut SceneReport) -> Result<()> {
    let plan = crate::cut::plan(s, profiles)?;
    rep.warnings
        .extend(plan.warnings.iter().map(|w| format!("{}: {w}", s.name)));
    let files: Vec<(PathBuf, Vec<u8>)> = crate::cut::render_files(&plan)
        .into_iter()
        .chain(crate::cut::preview_files(&plan, &s.name))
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
    Ok(())
}

/// One ribbon's prediction, from the cache or solved, with its summary line.
fn prediction(
    s: &Spec,
    profiles: &ProfileSet,
    dir: &Path,
    solver: &dyn Solver,
    rep: &mut SceneReport,
) -> Result<Prediction> {
    let (p, cached) = predict_cached(s, profiles, dir, solver, &mut rep.warnings)?;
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
        table::status(r),
        r.overcurvature.map_or("-".into(), |l| format!("{l:.4}")),
        r.facets.map_or("-".into(), |n| n.to_string()),
        r.triangles,
        r.iterations,
        if cached { " (cached)" } else { "" }
    ));
    Ok(p)
}

/// A prediction from the cache when its inputs are unchanged, else solved and stored.
fn predict_cached(
    spec: &Spec,
    profiles: &ProfileSet,
    dir: &Path,
    solver: &dyn Solver,
    warnings: &mut Vec<String>,
) -> Result<(Prediction, bool)> {
    let (inputs, w) = predict::inputs(spec, profiles)?;
    warnings.extend(w.into_iter().map(|w| format!("{}: {w}", spec.name)));
    // The strain range's ends, each cached by its own inputs, solved beside the nominal one
    // as `predict` does.
    let range = predict::uncertainty::strain_range(spec, profiles)?;
    let ends = match &range {
        Some(r) => predict::uncertainty::end_inputs(spec, profiles, r, &inputs)?,
        None => [None, None],
    };
    let end = |e: &Option<Inputs>| {
        e.as_ref()
            .map(|i| solve_cached(i, &spec.name, dir, solver).map(|(p, _)| p.record))
            .transpose()
    };
    let (nominal, (low, high)) = rayon::join(
        || solve_cached(&inputs, &spec.name, dir, solver),
        || rayon::join(|| end(&ends[0]), || end(&ends[1])),
    );
    let (mut p, cached) = nominal?;
    let (low, high) = (low?, high?);
    if let Some(range) = &range {
        let u = predict::uncertainty::summarize(
            range,
            [
                low.as_ref().unwrap_or(&p.record),
                &p.record,
                high.as_ref().unwrap_or(&p.record),
            ],
            [
                ends[0].as_ref().unwrap_or(&inputs),
                &inputs,
                ends[1].as_ref().unwrap_or(&inputs),
            ],
        );
        p.record.uncertainty = Some(u);
    }
    Ok((p, cached))
}

/// One solve from the cache when its inputs are unchanged, else solved and stored.
fn solve_cached(
    inputs: &Inputs,
    name: &str,
    dir: &Path,
    solver: &dyn Solver,
) -> Result<(Prediction, bool)> {
    let key = cache::cache_key(inputs);
    if let Some(mut p) = cache::load(dir, &key) {
        p.record.name = name.to_string();
        return Ok((p, true));
    }
    let p = solver.solve(inputs)?;
    cache::store(dir, &key, &p)?;
    Ok((p, false))
}

/// `as_built.json` of one ribbon (`[solver] as_built = true`): its two solves cached like
/// any other, and a summary line.
fn as_built(
    s: &Spec,
    profiles: &ProfileSet,
    dir: &Path,
    solver: &dyn Solver,
    nominal: &Prediction,
    rep: &mut SceneReport,
) -> Result<()> {
    let (inputs, _) = predict::inputs(s, profiles)?;
    let prep = predict::asbuilt::prepare(s, profiles, &inputs)?;
    let mut solve = |i: &Inputs| -> Result<Prediction> {
        let (p, cached) = solve_cached(i, &s.name, dir, solver)?;
        if cached {
            rep.solves_cached += 1;
        } else {
            rep.solves_run += 1;
        }
        Ok(p)
    };
    let c = solve(&prep.curvature_only)?;
    let f = solve(&prep.full)?;
    let a = predict::asbuilt::compare(prep, &nominal.record, &c.record, &f.record);
    let json = serde_json::to_string_pretty(&a).map_err(|source| Error::Json {
        what: format!("the as-built prediction of {}", s.name),
        source,
    })?;
    let path = dir.join(&s.name).join("as_built.json");
    crate::io::write_atomic(&path, (json + "\n").as_bytes())?;
    rep.summary.push(format!(
        "{}: as built, lambda {}{}",
        s.name,
        a.shape
            .overcurvature
            .map_or("-".into(), |l| format!("{l:.4}")),
        a.overcurvature_change.map_or(String::new(), |d| format!(
            " ({:+.2}% from nominal)",
            100.0 * d
        ))
    ));
    rep.files.push(path);
    Ok(())
}

/// `prediction.json` and the mesh files of one ribbon.
fn write_prediction(s: &Spec, p: &Prediction, dir: &Path, rep: &mut SceneReport) -> Result<()> {
    let sub = dir.join(&s.name);
    let json = serde_json::to_string_pretty(&p.record).map_err(|source| Error::Json {
        what: format!("the prediction of {}", s.name),
        source,
    })?;
    let files = vec![
        (sub.join("prediction.json"), (json + "\n").into_bytes()),
        (
            sub.join(format!("{}.ply", s.name)),
            record::ply(p).into_bytes(),
        ),
        (
            sub.join(format!("{}.obj", s.name)),
            record::obj(p).into_bytes(),
        ),
        (
            sub.join(format!("{}.glb", s.name)),
            crate::report::gltf::glb(&p.mesh, &s.name),
        ),
    ];
    crate::io::write_all_atomic(&files)?;
    rep.files.extend(files.into_iter().map(|(p, _)| p));
    Ok(())
}

/// The PLA ribbons' G-code: one bed when they share print settings and fit, else one file
/// each.
fn gcode(
    scene: &Scene,
    dir: &Path,
    profiles: &dyn Fn(&Spec) -> ProfileSet,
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
        .all(|w| bed::same_print_settings(&w[0].1, &w[1].1));
    if parts.len() > 1 && same_plan {
        let plan = &parts[0].1;
        let all: Vec<PlacedPart> = parts.iter().map(|p| p.0.clone()).collect();
        if let Some(placed) = bed::layout(&all, plan) {
            return one_bed(scene, dir, &placed, plan, rep);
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

/// Every placed part in one `<scene>.gcode`.
fn one_bed(
    scene: &Scene,
    dir: &Path,
    placed: &[PlacedPart],
    plan: &print::Plan,
    rep: &mut SceneReport,
) -> Result<()> {
    let out = print::gcode::emit(placed, plan)?;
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
    Ok(())
}

/// `report.html` with one section per ribbon, each with its 3-D view, and each ribbon's
/// figures.
fn report(
    scene: &Scene,
    dir: &Path,
    preds: &[(&Spec, Prediction)],
    rep: &mut SceneReport,
) -> Result<()> {
    let mut sections = Vec::new();
    let mut views = Vec::new();
    let mut files = Vec::new();
    for (i, (s, p)) in preds.iter().enumerate() {
        let named = figures(s, p);
        let sub = dir.join(&s.name);
        for (n, t) in &named {
            files.push((sub.join(n), t.clone().into_bytes()));
        }
        let mut notes = Vec::new();
        if s.ribbon.span.is_closed() {
            notes.push(
                "No overcurvature chart: a closed ring's midline must close on itself without \
                 stretching, so it cannot coil tighter than the flat ring (lambda stays 1); its \
                 frustration shows in the facets and the cross-section instead."
                    .to_string(),
            );
        }
        sections.push(Section {
            heading: s.name.clone(),
            rows: table::prediction_rows(&s.ribbon, &p.record),
            figures: named.into_iter().map(|(_, t)| t).collect(),
            notes,
        });
        views.push(Some(view3d(s, p, i)));
    }
    let html = page_with_views(
        &format!("ribbonfab report: {}", scene.name),
        &sections,
        &views,
    );
    files.push((dir.join("report.html"), html.into_bytes()));
    crate::io::write_all_atomic(&files)?;
    rep.summary
        .push(format!("report: {}", dir.join("report.html").display()));
    rep.files.extend(files.into_iter().map(|(p, _)| p));
    Ok(())
}

/// Where each vertex of the actuated mesh sat in the flat ribbon.
fn flat_positions(s: &Spec, p: &Prediction) -> Vec<[f64; 3]> {
    let flat = crate::shell::model::Geometry::Arc {
        mid_radius_mm: s.ribbon.mid_radius_mm,
    };
    p.mesh.coords.iter().map(|&c| flat.point(c)).collect()
}

/// The interactive view of one ribbon: its actuated mesh over the flat ribbon it came from.
fn view3d(s: &Spec, p: &Prediction, n: usize) -> String {
    let flat_mm = crate::report::view3d::rigid_fit(&flat_positions(s, p), &p.mesh.positions);
    let fields = [
        crate::report::view3d::Field {
            label: BENDING_LABEL,
            face_value: &p.mesh.bending_density,
        },
        crate::report::view3d::Field {
            label: STRETCHING_LABEL,
            face_value: &p.mesh.stretching_density,
        },
    ];
    crate::report::view3d::html(
        &crate::report::view3d::View {
            positions_mm: &p.mesh.positions,
            flat_mm: &flat_mm,
            faces: &p.mesh.faces,
            fields: &fields,
        },
        n,
    )
}

/// The shape, lambda (open ribbons only) and phase figures of one ribbon, with their file
/// names.
fn figures(s: &Spec, p: &Prediction) -> Vec<(&'static str, String)> {
    let r = &p.record;
    let point = Point {
        kappa_w: r.analytic.kappa_w,
        rtk2: r.analytic.rtk2,
        lambda: r.overcurvature,
        regime: Some(r.regime),
        label: s.name.clone(),
    };
    let flat_mm = flat_positions(s, p);
    let shape = shape_svg_with(
        &ShapeView {
            positions_mm: &p.mesh.positions,
            faces: &p.mesh.faces,
            face_value: &p.mesh.bending_density,
            value_label: BENDING_LABEL,
        },
        Some(&Reference {
            coords: &p.mesh.coords,
            flat_mm: &flat_mm,
        }),
        &format!("{}: actuated shape ({})", s.name, r.regime),
    );
    // The material's strain range, where the record has one, on both charts.
    let ranges: Vec<Range> = r.uncertainty.iter().map(|u| Range::of(u, &point)).collect();
    let phase = phase_chart_with_ranges(
        &crate::predict::analytic::CALIBRATION,
        std::slice::from_ref(&point),
        &ranges,
    );
    if s.ribbon.span.is_closed() {
        return vec![("shape.svg", shape), ("phase.svg", phase)];
    }
    // The ribbon's own finite-thickness curve, up to the closed torus.
    let ribbon = Ribbon {
        mid_radius_mm: s.ribbon.mid_radius_mm,
        width_mm: s.ribbon.width_mm,
        thickness_mm: r.thickness_mm,
        poisson: r.poisson,
    };
    let curve = revolution_curve(&ribbon, 2.0 * std::f64::consts::PI, 48);
    let lam = lambda_chart_with_ranges(std::slice::from_ref(&point), &ranges, &curve);
    vec![
        ("shape.svg", shape),
        ("lambda.svg", lam),
        ("phase.svg", phase),
    ]
}
