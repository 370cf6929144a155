//! `ribbonfab calibrate print` (coupons, measuring sheet and table) and `ribbonfab calibrate
//! fit` (the table back into a material profile; latex coupons' table into a sheet profile
//! with the fitted curvature gain).

use super::{Context, Outcome};
use crate::calibrate::{self, coupons, fit as fitting, gain, profile, sheet};
use crate::error::{Error, Result};
use crate::print::gcode::{duration, num};
use crate::profile::{Material, ProfileSet};
use crate::theory::{Bilayer, Ply};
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

/// Fit `measured` and write the new profile to `out` (its file stem names it): the strains
/// of printed coupons for a filament `material`, the curvature gain of latex coupons
/// (passive sheet the same as the active) for a sheet.
pub fn fit(measured: &Path, material: &str, out: &Path, ctx: &Context) -> Result<Outcome> {
    fit_with(measured, material, None, out, ctx)
}

/// [`fit`], with the latex coupons' passive sheet `passive` (default: `material`).
pub fn fit_with(
    measured: &Path,
    material: &str,
    passive: Option<&str>,
    out: &Path,
    ctx: &Context,
) -> Result<Outcome> {
    let text = std::fs::read_to_string(measured).map_err(|e| Error::io(measured, e))?;
    let origin = measured.display().to_string();
    let base = profiles(ctx).material(material)?;
    match (base.kind.as_str(), passive) {
        ("sheet", _) => return fit_gain(&text, &origin, material, passive, out, ctx),
        ("filament", None) => {}
        ("filament", Some(p)) => {
            return Err(Error::invalid(
                "--passive",
                p,
                "only for latex coupons (a sheet --material); printed coupons are one filament",
            ))
        }
        _ => {
            return Err(Error::invalid(
                "--material",
                material,
                "a filament profile (printed coupons) or a sheet profile (latex coupons)",
            ))
        }
    }
    let rows = fitting::read_csv(&text, &origin)?;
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

/// A sheet as one ply of Timoshenko's bilayer.
fn ply(key: &str, name: &str, m: &Material) -> Result<Ply> {
    match m.thickness_mm {
        Some(t) if m.kind == "sheet" && t > 0.0 && m.young_mpa > 0.0 => Ok(Ply {
            thickness_mm: t,
            young_mpa: m.young_mpa,
        }),
        _ => Err(Error::invalid(
            key,
            name,
            "a sheet profile with thickness_mm and young_mpa > 0 (the coupons' sheets)",
        )),
    }
}

/// Latex coupons: fit the curvature per unit pre-stretch and write the active sheet's profile
/// with it.
fn fit_gain(
    text: &str,
    origin: &str,
    material: &str,
    passive: Option<&str>,
    out: &Path,
    ctx: &Context,
) -> Result<Outcome> {
    let set = profiles(ctx);
    let active = set.material(material)?;
    let passive_name = passive.unwrap_or(material);
    let bilayer = Bilayer {
        first: ply("--material", material, &active)?,
        second: ply("--passive", passive_name, &set.material(passive_name)?)?,
    };
    let rows = gain::read_csv(text, origin, bilayer.thickness_mm())?;
    let f = gain::fit(&rows, bilayer.gain_per_mm())?;
    let name = crate::io::name_from_stem(out, "calibrated");
    let sheets = format!(
        "{material} {} mm stretched, {passive_name} {} mm glued",
        num(bilayer.first.thickness_mm, 3),
        num(bilayer.second.thickness_mm, 3)
    );
    let body =
        profile::gain_profile_text(&active, &f, &name, &sheets, origin, &profile::today_utc())?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    crate::io::write_atomic(out, body.as_bytes())?;
    Ok(Outcome {
        warnings: f.rejected.clone(),
        summary: vec![
            format!(
                "fitted {} latex coupons: curvature {:.4} +- {:.4} /mm per unit pre-stretch (one standard error), {:.3} +- {:.3} x Timoshenko's {:.4} /mm",
                f.rows.len(),
                f.gain_per_mm,
                f.gain_se_per_mm,
                f.factor(),
                f.factor_se(),
                f.timoshenko_per_mm
            ),
            format!(
                "wrote {}: use it with active = \"{name}\" in [cut] (from a profiles/ folder beside the spec, or --profiles)",
                out.display()
            ),
        ],
    })
}
