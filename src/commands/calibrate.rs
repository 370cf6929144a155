//! `ribbonfab calibrate print` (coupons, measuring sheet and table) and `ribbonfab calibrate
//! fit` (the table back into a material profile).

use super::{Context, Outcome};
use crate::calibrate::{self, coupons, fit as fitting, profile, sheet};
use crate::error::{Error, Result};
use crate::print::gcode::{duration, num};
use crate::profile::ProfileSet;
use std::path::Path;

fn profiles(ctx: &Context) -> ProfileSet {
    ProfileSet::new(ctx.profiles_dir.as_deref(), None)
}

/// Write `coupons.gcode`, `sheet.svg` and `measuring.csv` into `dir`.
pub fn print(o: &calibrate::Options, dir: &Path, ctx: &Context) -> Result<Outcome> {
    let cp = calibrate::generate(o, &profiles(ctx))?;
    // Read the file back before writing it, as `ribbonfab print` does.
    crate::print::parse::parse(&cp.gcode.text).map_err(|message| Error::ReadBack { message })?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    crate::io::remove_stale_temps(dir);
    let file = |name: &str| crate::io::inside(dir, Path::new(name));
    let (g, s, m) = (
        file("coupons.gcode")?,
        file("sheet.svg")?,
        file("measuring.csv")?,
    );
    crate::io::write_all_atomic(&[
        (g.clone(), cp.gcode.text.clone().into_bytes()),
        (s.clone(), sheet::render().into_bytes()),
        (m.clone(), coupons::measuring_csv(&cp).into_bytes()),
    ])?;
    let st = &cp.gcode.stats;
    let radii: Vec<String> = (1..=o.max_layers)
        .filter_map(|n| cp.coupons.iter().find(|c| c.active_layers == n))
        .map(|c| {
            let h = cp.plan.passive_layer_mm + c.active_layers as f64 * cp.plan.active_layer_mm;
            num(
                1.0 / coupons::nominal_kappa_per_mm(c, &cp.plan) - 0.5 * h,
                1,
            )
        })
        .collect();
    Ok(Outcome {
        warnings: Vec::new(),
        summary: vec![
            format!(
                "wrote {}: {} coupons {} x {} mm ({} mm passive + 1..{} x {} mm active, coupon k has k teeth), {:.0} mm of filament, about {}",
                g.display(),
                cp.coupons.len(),
                num(o.length_mm, 1),
                num(o.width_mm, 1),
                cp.plan.passive_layer_mm,
                o.max_layers,
                cp.plan.active_layer_mm,
                st.filament_mm,
                duration(st.time_s)
            ),
            format!(
                "nominal concave radii for 1..{} active layers (strains {} passive / {} active): {} mm",
                o.max_layers,
                cp.plan.passive_strain,
                cp.plan.active_strain,
                radii.join(", ")
            ),
            format!("wrote {} (print at 100%) and {} (fill it in after the bath)", s.display(), m.display()),
        ],
    })
}

/// Fit `measured` and write the new profile to `out` (its file stem names it).
pub fn fit(measured: &Path, material: &str, out: &Path, ctx: &Context) -> Result<Outcome> {
    let text = std::fs::read_to_string(measured).map_err(|e| Error::io(measured, e))?;
    let origin = measured.display().to_string();
    let rows = fitting::read_csv(&text, &origin)?;
    let base = profiles(ctx).material(material)?;
    if base.kind != "filament" {
        return Err(Error::invalid(
            "--material",
            material,
            "a filament profile (the coupons are printed)",
        ));
    }
    let f = fitting::fit(&rows, base.passive_strain.unwrap_or(0.0))?;
    let name = crate::io::name_from_stem(out, "calibrated");
    let body = profile::profile_text(&base, &f, &name, &origin, &profile::today_utc())?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    crate::io::write_atomic(out, body.as_bytes())?;
    let passive = match f.passive_strain_se {
        Some(se) => format!("{:.4} +- {:.4}", f.passive_strain, se),
        None => format!(
            "{:.4} (kept from `{material}`: no length_after_mm measured)",
            f.passive_strain
        ),
    };
    Ok(Outcome {
        warnings: f.rejected.clone(),
        summary: vec![
            format!(
                "fitted {} coupons: passive strain {passive}, active strain {:.4} +- {:.4} (one standard error)",
                f.rows.len(),
                f.active_strain,
                f.active_strain_se
            ),
            format!(
                "wrote {}: use it with material = \"{name}\" in [print] (from a profiles/ folder beside the spec, or --profiles)",
                out.display()
            ),
        ],
    })
}
