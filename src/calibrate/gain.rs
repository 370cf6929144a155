//! The latex route's curvature gain from measured coupons.
//!
//! A latex coupon is a strip of the active sheet stretched uniformly by a known pre-stretch
//! e, the passive sheet glued on and cured, and the strip cut out along the stretch and
//! released: it curls with `kappa = g e` (Timoshenko, linear in the strain: the same law
//! the cut plan inverts for its pre-stretch, [`crate::theory::latex`]). Each coupon thus
//! measures the gain `g_i = kappa_i / e_i`. A radius is read to a fraction of itself, so the
//! `g_i` scatter alike whatever the stretch, and the least-squares gain (weights `e_i^2 /
//! kappa_i^2`, constant relative scatter) is their mean, with standard error `s / sqrt(m)`.
//! The profile stores the gain over Timoshenko's for the same sheets, so that a ribbon cut
//! from other thicknesses keeps Timoshenko's dependence on them.
//!
//! A coupon whose `g_i` lies more than [`REJECT_T`] standard deviations from the mean of the
//! others (over their scatter and that mean's own uncertainty) is left out with a message
//! naming its line.

use super::fit::{cell, concave_radius, need, REJECT_T};
use crate::error::{Error, Result};

/// The latex measuring table's columns.
pub const HEADER: &str = "coupon,pre_stretch,radius_mm,chord_mm,sagitta_mm";

/// One measured latex coupon.
#[derive(Debug, Clone, PartialEq)]
pub struct GainRow {
    /// 1-based line in the file, for messages.
    pub line: usize,
    /// The coupon's number.
    pub coupon: u32,
    /// The strain the active sheet was stretched by before gluing, `(L - L0) / L0`.
    pub pre_stretch: f64,
    /// Curvature of the mid-thickness: one over the concave radius plus half the thickness.
    pub kappa_per_mm: f64,
}

fn read_row(
    cells: &[&str],
    line: usize,
    origin: &str,
    thickness_mm: f64,
) -> Result<Option<GainRow>> {
    let get = |k: usize, name: &str| cell(cells, k, name, line, origin);
    let id = need(get(0, "coupon")?, "coupon", line, origin)?;
    if id.fract() != 0.0 || id > 1e6 {
        return Err(Error::invalid(
            &format!("{origin} line {line}, coupon"),
            id,
            "a whole number",
        ));
    }
    let key = || format!("{origin} line {line}, pre_stretch");
    let raw = cells.get(1).map_or("", |c| c.trim());
    let stretch = match cell(cells, 1, "pre_stretch", line, origin) {
        Ok(v) => need(v, "pre_stretch", line, origin)?,
        Err(_) => {
            return Err(Error::invalid(
                &key(),
                format!("{raw:?}"),
                "a positive strain, (L - L0) / L0",
            ))
        }
    };
    if stretch > 10.0 {
        return Err(Error::invalid(
            &key(),
            stretch,
            "a strain, (L - L0) / L0: 0.3 for a strip stretched by 30%, not 30",
        ));
    }
    let concave = concave_radius(
        get(2, "radius_mm")?,
        get(3, "chord_mm")?,
        get(4, "sagitta_mm")?,
        line,
        origin,
    )?;
    Ok(concave.map(|r| GainRow {
        line,
        coupon: id as u32,
        pre_stretch: stretch,
        kappa_per_mm: 1.0 / (r + 0.5 * thickness_mm),
    }))
}

/// Read the latex measuring table; `thickness_mm` is the bilayer's (the concave radius plus
/// half of it is the mid-thickness radius). Lines starting with `#` and coupons with no
/// radius are skipped.
pub fn read_csv(text: &str, origin: &str, thickness_mm: f64) -> Result<Vec<GainRow>> {
    let mut rows = Vec::new();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let t = raw.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = t.split(',').collect();
        if !header_seen {
            let got: Vec<&str> = cells.iter().map(|c| c.trim()).collect();
            if got != HEADER.split(',').collect::<Vec<_>>() {
                return Err(Error::invalid(
                    &format!("{origin} line {line}"),
                    format!("{t:?}"),
                    format!("the latex coupons' header `{HEADER}`"),
                ));
            }
            header_seen = true;
            continue;
        }
        if let Some(r) = read_row(&cells, line, origin, thickness_mm)? {
            rows.push(r);
        }
    }
    Ok(rows)
}

/// The fitted gain.
#[derive(Debug, Clone, PartialEq)]
pub struct GainFit {
    /// kappa per unit pre-stretch.
    pub gain_per_mm: f64,
    /// Its standard error.
    pub gain_se_per_mm: f64,
    /// Timoshenko's gain for the same sheets.
    pub timoshenko_per_mm: f64,
    /// Rows used.
    pub rows: Vec<GainRow>,
    /// One message per row left out, naming its line.
    pub rejected: Vec<String>,
}

impl GainFit {
    /// The gain over Timoshenko's (what the profile stores).
    pub fn factor(&self) -> f64 {
        self.gain_per_mm / self.timoshenko_per_mm
    }

    /// Its standard error.
    pub fn factor_se(&self) -> f64 {
        self.gain_se_per_mm / self.timoshenko_per_mm
    }
}

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.len() as f64;
    let mean = v.iter().sum::<f64>() / m;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0);
    (mean, var.sqrt())
}

/// The row whose gain lies furthest from the mean of the others, in their standard
/// deviations (externally studentized).
fn worst(gains: &[f64]) -> Option<(usize, f64)> {
    let m = gains.len();
    let mut best: Option<(usize, f64)> = None;
    for i in 0..m {
        let rest: Vec<f64> = (0..m).filter(|&j| j != i).map(|j| gains[j]).collect();
        let (mean, sd) = mean_sd(&rest);
        let t = (gains[i] - mean) / (sd * (1.0 + 1.0 / rest.len() as f64).sqrt()).max(1e-300);
        if best.is_none_or(|b| t.abs() > b.1.abs()) {
            best = Some((i, t));
        }
    }
    best
}

/// Fit the gain to `rows`; `timoshenko_per_mm` is Timoshenko's for the coupons' sheets.
pub fn fit(rows: &[GainRow], timoshenko_per_mm: f64) -> Result<GainFit> {
    let mut rows = rows.to_vec();
    let gain = |r: &GainRow| r.kappa_per_mm / r.pre_stretch;
    let mut rejected = Vec::new();
    // At most a quarter of the rows may be left out, and at least three must stay.
    let max_out = rows.len() / 4;
    while rejected.len() < max_out && rows.len() > 4 {
        let gains: Vec<f64> = rows.iter().map(gain).collect();
        let Some((i, t)) = worst(&gains) else { break };
        if t.abs() <= REJECT_T {
            break;
        }
        let r = rows.remove(i);
        rejected.push(format!(
            "line {} (coupon {}, pre-stretch {}) left out: its curvature per unit stretch {:.4} /mm is {:.1} standard deviations from the other coupons'; measure it again",
            r.line,
            r.coupon,
            r.pre_stretch,
            gains[i],
            t.abs()
        ));
    }
    if rows.len() < 3 {
        return Err(Error::invalid(
            "MEASURED.csv",
            format!("{} measured rows", rows.len()),
            "at least 3 coupons with a radius (or a chord and a sagitta)",
        ));
    }
    let gains: Vec<f64> = rows.iter().map(gain).collect();
    let (g, sd) = mean_sd(&gains);
    Ok(GainFit {
        gain_per_mm: g,
        gain_se_per_mm: sd / (gains.len() as f64).sqrt(),
        timoshenko_per_mm,
        rows,
        rejected,
    })
}
