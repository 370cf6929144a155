//! `ribbonfab cut SPEC -o DIR`: the latex route's four laser files and their two previews,
//! written all or none.

use super::{Context, Outcome};
use crate::cut;
use crate::error::{Error, Result};
use crate::spec::Spec;
use std::path::Path;

/// Run `ribbonfab cut`: plan, render, write `strips.{svg,dxf}` and `ribbon.{svg,dxf}` into
/// `out`, and report the pre-stretch.
pub fn run(spec_path: &Path, out: Option<&Path>, ctx: &Context) -> Result<Outcome> {
    let out = out.ok_or_else(|| Error::Missing {
        key: "--output".into(),
        hint: "give the folder for the laser files with -o DIR".into(),
    })?;
    let (spec, spec_warnings) = Spec::load(spec_path)?;
    let plan = cut::plan(&spec, &ctx.profiles(spec_path))?;
    let files: Vec<_> = cut::render_files(&plan)
        .into_iter()
        .chain(cut::preview_files(&plan, &spec.name))
        .map(|(name, text)| (out.join(name), text.into_bytes()))
        .collect();
    crate::io::write_all_atomic(&files)?;

    let mut warnings = super::lines(spec_warnings);
    warnings.extend(plan.warnings.iter().cloned());
    let [ki, km, ko] = plan.kappa_across_per_mm();
    let r = &plan.ribbon;
    let mut summary = vec![
        format!(
            "bilayer: {} {} mm / {} {} mm, Timoshenko gain {:.4} 1/mm per unit strain{}",
            plan.active.name,
            plan.bilayer.first.thickness_mm,
            plan.passive.name,
            plan.bilayer.second.thickness_mm,
            plan.bilayer.gain_per_mm(),
            match plan.active.curvature_gain_factor {
                Some(f) => format!(
                    " (calibrated: {f} x, {:.4} 1/mm)",
                    plan.curvature.gain_per_mm
                ),
                None => String::new(),
            }
        ),
        format!(
            "slit band r_min = {} mm, r_max = {} mm; {} slits every {:.4} deg{}",
            cut::num(plan.r_min_mm),
            cut::num(plan.r_max_mm),
            plan.slit_count,
            plan.pitch_rad.to_degrees(),
            if plan.slits_closed { " all round" } else { "" }
        ),
        format!(
            "pre-stretch eps0 = {:.5}, delta = {:.4} mm (strain {:.5} at r_min, {:.5} at r_max)",
            plan.eps0(),
            plan.displacement_mm(),
            plan.max_strain(),
            plan.curvature.profile.strain(plan.r_max_mm)
        ),
        format!(
            "stretched, the strips span r = {} .. {:.4} mm (hub held); the ribbon's edges at {} and {} mm are strip material cut at {:.4} and {:.4} mm",
            cut::num(plan.r_min_mm),
            plan.stretched_radius_mm(plan.r_max_mm),
            cut::num(r.inner_radius_mm()),
            cut::num(r.outer_radius_mm()),
            flat_radius(&plan, r.inner_radius_mm()),
            flat_radius(&plan, r.outer_radius_mm()),
        ),
        format!(
            "kappa = {ki:.5} / {km:.5} / {ko:.5} 1/mm at r = {} / {} / {} mm: {:.2}% variation across the ribbon",
            cut::num(r.inner_radius_mm()),
            cut::num(r.mid_radius_mm),
            cut::num(r.outer_radius_mm()),
            100.0 * plan.kappa_variation()
        ),
        format!(
            "frame radius {} mm, sheet {} mm square, kerf {} mm",
            cut::num(plan.frame_radius_mm),
            cut::num(plan.sheet_size_mm),
            plan.laser.kerf_mm
        ),
    ];
    for (p, _) in &files {
        summary.push(format!("wrote {}", p.display()));
    }
    Ok(Outcome { warnings, summary })
}

/// Invert [`cut::Plan::stretched_radius_mm`] (monotone) by bisection on the band.
fn flat_radius(plan: &cut::Plan, stretched_mm: f64) -> f64 {
    let (mut lo, mut hi) = (plan.r_min_mm, plan.r_max_mm);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if plan.stretched_radius_mm(mid) < stretched_mm {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
