//! A fitted material profile: the base profile with the fitted strains and their standard
//! errors, and the fit's provenance (date, coupons, residuals) as TOML comments, so that
//! `print`, `cut` and `predict` read it like any other profile; for latex coupons, the
//! active sheet's profile with the fitted curvature gain.

use super::fit::Fit;
use super::gain::GainFit;
use crate::error::{Error, Result};
use crate::print::gcode::num;
use crate::profile::Material;

/// Today's date (UTC) as `YYYY-MM-DD`, from the system clock (civil-from-days).
pub fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The new profile's text: `base` with the fitted strains, named `name`, fitted from
/// `source` on `date`.
pub fn profile_text(
    base: &Material,
    fit: &Fit,
    name: &str,
    source: &str,
    date: &str,
) -> Result<String> {
    if fit.active_strain >= fit.passive_strain {
        return Err(Error::invalid(
            "active_strain (fitted)",
            num(fit.active_strain, 4),
            format!(
                "below the passive strain {}: these coupons curl the wrong way for a ribbon; check the layer counts in the table",
                num(fit.passive_strain, 4)
            ),
        ));
    }
    let mut m = base.clone();
    m.name = name.to_string();
    m.passive_strain = Some(round(fit.passive_strain));
    m.active_strain = Some(round(fit.active_strain));
    m.passive_strain_se = fit.passive_strain_se.map(round);
    m.active_strain_se = Some(round(fit.active_strain_se));
    let (body, mut out) = body_and_provenance(&m, &base.name, source, date)?;
    let passive = match fit.passive_strain_se {
        Some(se) => format!("{} +- {}", num(fit.passive_strain, 4), num(se, 4)),
        None => format!(
            "{} (the base profile's: no length was measured)",
            num(fit.passive_strain, 4)
        ),
    };
    out.push_str(&format!(
        "# Strains (Timoshenko, least squares over {} coupons): passive {passive}, active {} +- {} (one standard error).\n",
        fit.rows.len(),
        num(fit.active_strain, 4),
        num(fit.active_strain_se, 4)
    ));
    for r in &fit.rejected {
        out.push_str(&format!("# {r}\n"));
    }
    out.push_str("# Residuals: line, coupon, concave radius measured / fitted (mm), mid-thickness strain measured / fitted\n");
    for r in &fit.residuals {
        let strain = r.length_strain.map_or("-".to_string(), |s| num(s, 4));
        out.push_str(&format!(
            "#   {}, {}, {} / {}, {strain} / {}\n",
            r.line,
            r.coupon,
            num(r.radius_mm, 2),
            num(r.fitted_radius_mm, 2),
            num(r.fitted_length_strain, 4)
        ));
    }
    out.push_str(&body);
    Ok(out)
}

/// The fitted profile `m` as TOML, and the first comment line: where it was fitted from,
/// when, and the profile it started from.
fn body_and_provenance(
    m: &Material,
    base_name: &str,
    source: &str,
    date: &str,
) -> Result<(String, String)> {
    let name = &m.name;
    let body = toml::to_string(m).map_err(|e| Error::Profile {
        kind: "material".into(),
        name: name.clone(),
        message: format!("could not be written as TOML: {e}"),
    })?;
    let head = format!(
        "# {name}: calibrated from {source} on {date} by `ribbonfab calibrate fit`, based on the `{base_name}` profile.\n"
    );
    Ok((body, head))
}

/// Five significant decimals: enough for a strain, short in the file.
fn round(v: f64) -> f64 {
    (v * 1e5).round() / 1e5
}

/// The new sheet profile's text: `base` (the active sheet the coupons were stretched from)
/// with the fitted gain over Timoshenko's, named `name`, fitted from `source` on `date`;
/// `sheets` names the two sheets and their thicknesses for the comment.
pub fn gain_profile_text(
    base: &Material,
    fit: &GainFit,
    name: &str,
    sheets: &str,
    source: &str,
    date: &str,
) -> Result<String> {
    let mut m = base.clone();
    m.name = name.to_string();
    m.curvature_gain_factor = Some(round(fit.factor()));
    m.curvature_gain_factor_se = Some(round(fit.factor_se()));
    let (body, mut out) = body_and_provenance(&m, &base.name, source, date)?;
    out.push_str(&format!(
        "# Curvature per unit pre-stretch over {} coupons ({sheets}): {} +- {} /mm (one standard error), Timoshenko's {} /mm: factor {} +- {}.\n",
        fit.rows.len(),
        num(fit.gain_per_mm, 4),
        num(fit.gain_se_per_mm, 4),
        num(fit.timoshenko_per_mm, 4),
        num(fit.factor(), 4),
        num(fit.factor_se(), 4)
    ));
    out.push_str("# The factor applies where this profile is a [cut] table's `active` sheet.\n");
    for r in &fit.rejected {
        out.push_str(&format!("# {r}\n"));
    }
    out.push_str(
        "# Residuals: line, coupon, pre-stretch, mid-thickness radius measured / fitted (mm)\n",
    );
    for r in &fit.rows {
        out.push_str(&format!(
            "#   {}, {}, {}, {} / {}\n",
            r.line,
            r.coupon,
            num(r.pre_stretch, 4),
            num(1.0 / r.kappa_per_mm, 2),
            num(1.0 / (fit.gain_per_mm * r.pre_stretch), 2)
        ));
    }
    out.push_str(&body);
    Ok(out)
}
