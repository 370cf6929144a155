//! The strains from measured coupons, by least squares over Timoshenko's formula.
//!
//! Both layers are the same PLA (modulus ratio 1), so a coupon of passive thickness t_p
//! (strain e_p) and active thickness t_a = n h_a (strain e_a along the lines) curls with
//! `kappa = g(t_p, t_a) (e_p - e_a)` ([`crate::theory::Bilayer`]): a radius measures the
//! mismatch `kappa / g = e_p - e_a`, the same for every layer count. What separates the two
//! strains is the length change: with equal moduli the force balance puts the strain of the
//! mid-thickness at the thickness-weighted mean `(t_p e_p + t_a e_a) / (t_p + t_a)`, whose
//! weights change with n. Both kinds of row are linear in (e_p, e_a), so the fit is linear
//! least squares, each kind weighted by its own scatter (estimated from its residuals), and
//! the standard errors are the square roots of the covariance's diagonal. Without any length
//! row only the mismatch is measured: e_p then stays the base profile's and e_a is fitted.
//!
//! A row whose residual, predicted from a fit without it, lies more than [`REJECT_T`] of its
//! standard deviations away is left out with a message naming its line.

use crate::error::{Error, Result};
use crate::theory::{Bilayer, Ply};

/// The measuring table's columns.
pub const HEADER: &str = "coupon,active_layers,passive_layer_mm,active_layer_mm,length_mm,radius_mm,chord_mm,sagitta_mm,length_after_mm,nominal_radius_mm";

/// A row further than this many standard deviations from the fit of the others is left out.
pub const REJECT_T: f64 = 4.0;

/// One measured coupon.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// 1-based line in the file, for messages.
    pub line: usize,
    /// Coupon number (its teeth).
    pub coupon: u32,
    /// Active layers printed.
    pub active_layers: u32,
    /// Passive layer thickness.
    pub passive_layer_mm: f64,
    /// Thickness of one active layer.
    pub active_layer_mm: f64,
    /// Printed length.
    pub length_mm: f64,
    /// Curvature of the mid-thickness, from the radius (or chord and sagitta) of the concave
    /// face plus half the thickness.
    pub kappa_per_mm: Option<f64>,
    /// Strain of the mid-thickness along the strip, from the length of the convex face.
    pub length_strain: Option<f64>,
}

impl Row {
    fn thicknesses(&self) -> (f64, f64) {
        (
            self.passive_layer_mm,
            self.active_layers as f64 * self.active_layer_mm,
        )
    }

    /// Timoshenko's kappa per unit mismatch for this coupon.
    pub fn gain_per_mm(&self) -> f64 {
        let (tp, ta) = self.thicknesses();
        Bilayer {
            first: Ply {
                thickness_mm: tp,
                young_mpa: 1.0,
            },
            second: Ply {
                thickness_mm: ta,
                young_mpa: 1.0,
            },
        }
        .gain_per_mm()
    }

    /// The passive layer's weight in the mid-thickness strain.
    pub fn passive_weight(&self) -> f64 {
        let (tp, ta) = self.thicknesses();
        tp / (tp + ta)
    }

    /// Total thickness.
    pub fn thickness_mm(&self) -> f64 {
        let (tp, ta) = self.thicknesses();
        tp + ta
    }
}

/// Cell `k` of a row: None when empty, else a positive number (named by its line and column).
pub(super) fn cell(
    cells: &[&str],
    k: usize,
    name: &str,
    line: usize,
    origin: &str,
) -> Result<Option<f64>> {
    let s = cells.get(k).map_or("", |s| s.trim());
    if s.is_empty() {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(Some(v)),
        _ => Err(Error::invalid(
            &format!("{origin} line {line}, {name}"),
            format!("{s:?}"),
            "a positive number in mm, or an empty cell",
        )),
    }
}

/// A cell that must be given.
pub(super) fn need(v: Option<f64>, name: &str, line: usize, origin: &str) -> Result<f64> {
    v.ok_or_else(|| Error::Missing {
        key: format!("{origin} line {line}, {name}"),
        hint: "copy it from the measuring table `ribbonfab calibrate print` wrote".into(),
    })
}

/// The concave face's radius from the measured radius, else from the chord and the sagitta
/// (`R = c^2 / (8 s) + s / 2`); None when neither was measured.
pub(super) fn concave_radius(
    radius: Option<f64>,
    chord: Option<f64>,
    sagitta: Option<f64>,
    line: usize,
    origin: &str,
) -> Result<Option<f64>> {
    match (radius, chord, sagitta) {
        (Some(r), _, _) => Ok(Some(r)),
        (None, Some(c), Some(s)) => Ok(Some(0.5 * s + c * c / (8.0 * s))),
        (None, None, None) => Ok(None),
        _ => Err(Error::Missing {
            key: format!("{origin} line {line}, chord_mm and sagitta_mm"),
            hint: "give both (or radius_mm instead)".into(),
        }),
    }
}

/// One CSV line into a row; `Ok(None)` when the coupon was not measured.
fn read_row(cells: &[&str], line: usize, origin: &str) -> Result<Option<Row>> {
    let get = |k: usize, name: &str| cell(cells, k, name, line, origin);
    let int = |k: usize, name: &str| -> Result<u32> {
        let v = need(get(k, name)?, name, line, origin)?;
        if v.fract() != 0.0 || v > 1000.0 {
            return Err(Error::invalid(
                &format!("{origin} line {line}, {name}"),
                v,
                "a whole number",
            ));
        }
        Ok(v as u32)
    };
    let coupon = int(0, "coupon")?;
    let active_layers = int(1, "active_layers")?;
    let tp = need(
        get(2, "passive_layer_mm")?,
        "passive_layer_mm",
        line,
        origin,
    )?;
    let ta = need(get(3, "active_layer_mm")?, "active_layer_mm", line, origin)?;
    let length = need(get(4, "length_mm")?, "length_mm", line, origin)?;
    let radius = get(5, "radius_mm")?;
    let (chord, sagitta) = (get(6, "chord_mm")?, get(7, "sagitta_mm")?);
    let after = get(8, "length_after_mm")?;
    let h = tp + active_layers as f64 * ta;
    let concave = concave_radius(radius, chord, sagitta, line, origin)?;
    let kappa = concave.map(|r| 1.0 / (r + 0.5 * h));
    let length_strain = match (after, kappa) {
        (Some(a), Some(k)) => Some(a / length - 1.0 - 0.5 * h * k),
        (Some(_), None) => {
            return Err(Error::Missing {
                key: format!("{origin} line {line}, radius_mm"),
                hint: "a length after the bath needs the radius too: the convex face is longer than the mid-thickness by h/2R".into(),
            })
        }
        (None, _) => None,
    };
    if kappa.is_none() {
        return Ok(None);
    }
    Ok(Some(Row {
        line,
        coupon,
        active_layers,
        passive_layer_mm: tp,
        active_layer_mm: ta,
        length_mm: length,
        kappa_per_mm: kappa,
        length_strain,
    }))
}

/// Read the measuring table (the CSV `ribbonfab calibrate print` writes, filled in). Lines
/// starting with `#` and coupons with no measurement are skipped.
pub fn read_csv(text: &str, origin: &str) -> Result<Vec<Row>> {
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
            let want: Vec<&str> = HEADER.split(',').collect();
            let got: Vec<&str> = cells.iter().map(|c| c.trim()).collect();
            if got.len() < 9 || got[..9] != want[..9] {
                return Err(Error::invalid(
                    &format!("{origin} line {line}"),
                    format!("{t:?}"),
                    format!("the header `{HEADER}`"),
                ));
            }
            header_seen = true;
            continue;
        }
        if let Some(r) = read_row(&cells, line, origin)? {
            rows.push(r);
        }
    }
    Ok(rows)
}

/// What the rows measure: `a . x = y` with `x = (e_p, e_a)`, or `x = (e_a)` with e_p fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Equation {
    a: [f64; 2],
    y: f64,
    /// 0: a curvature, 1: a length change.
    kind: usize,
    /// Index into the rows.
    row: usize,
}

fn equations(rows: &[Row], fixed_passive: Option<f64>) -> Vec<Equation> {
    let mut out = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        if let Some(k) = r.kappa_per_mm {
            let de = k / r.gain_per_mm();
            out.push(match fixed_passive {
                Some(ep) => Equation {
                    a: [-1.0, 0.0],
                    y: de - ep,
                    kind: 0,
                    row: i,
                },
                None => Equation {
                    a: [1.0, -1.0],
                    y: de,
                    kind: 0,
                    row: i,
                },
            });
        }
        if let Some(e) = r.length_strain {
            let w = r.passive_weight();
            out.push(match fixed_passive {
                Some(ep) => Equation {
                    a: [1.0 - w, 0.0],
                    y: e - w * ep,
                    kind: 1,
                    row: i,
                },
                None => Equation {
                    a: [w, 1.0 - w],
                    y: e,
                    kind: 1,
                    row: i,
                },
            });
        }
    }
    out
}

/// A weighted least-squares solution: the estimate, its covariance, each equation's
/// residual and each kind's variance.
#[derive(Debug, Clone, PartialEq)]
struct Solution {
    x: [f64; 2],
    cov: [[f64; 2]; 2],
    residuals: Vec<f64>,
    variance: [f64; 2],
}

/// Solve `eqs` (p = 1 or 2 unknowns) with each kind weighted by the inverse of its own
/// residual variance: an unweighted solve gives the variances, one weighted solve the
/// estimate (iterating further lets a kind whose scatter came out small by chance pull the
/// fit to itself and shrink its own scatter more). The covariance is scaled by the weighted
/// residuals' reduced chi-square. None when underdetermined.
fn solve(eqs: &[Equation], p: usize) -> Option<Solution> {
    let m = eqs.len();
    if m <= p {
        return None;
    }
    let mut variance = [1.0f64; 2];
    let mut sol = None;
    for round in 0..2 {
        let w = |e: &Equation| 1.0 / variance[e.kind];
        let mut n = [[0.0f64; 2]; 2];
        let mut b = [0.0f64; 2];
        for e in eqs {
            for (i, row) in n.iter_mut().enumerate().take(p) {
                b[i] += w(e) * e.a[i] * e.y;
                for (j, v) in row.iter_mut().enumerate().take(p) {
                    *v += w(e) * e.a[i] * e.a[j];
                }
            }
        }
        let cov = if p == 1 {
            [[1.0 / n[0][0], 0.0], [0.0, 0.0]]
        } else {
            let det = n[0][0] * n[1][1] - n[0][1] * n[1][0];
            if det.abs() <= 1e-12 * (n[0][0] * n[1][1]).abs() {
                return None;
            }
            [
                [n[1][1] / det, -n[0][1] / det],
                [-n[1][0] / det, n[0][0] / det],
            ]
        };
        let x = [
            cov[0][0] * b[0] + cov[0][1] * b[1],
            cov[1][0] * b[0] + cov[1][1] * b[1],
        ];
        let residuals: Vec<f64> = eqs
            .iter()
            .map(|e| e.y - e.a[0] * x[0] - e.a[1] * x[1])
            .collect();
        // Each kind's variance from its residuals, with its share of the degrees of freedom;
        // a kind with too few rows takes the pooled variance.
        let dof = (m - p) as f64 / m as f64;
        let pooled = residuals.iter().map(|r| r * r).sum::<f64>() / (m - p) as f64;
        let mut next = [pooled.max(1e-30); 2];
        for (k, v) in next.iter_mut().enumerate() {
            let rs: Vec<f64> = eqs
                .iter()
                .zip(&residuals)
                .filter(|(e, _)| e.kind == k)
                .map(|(_, r)| *r)
                .collect();
            if rs.len() >= 3 {
                *v = (rs.iter().map(|r| r * r).sum::<f64>() / (rs.len() as f64 * dof)).max(1e-30);
            }
        }
        if round == 1 {
            let chi2: f64 = eqs
                .iter()
                .zip(&residuals)
                .map(|(e, r)| r * r / variance[e.kind])
                .sum::<f64>()
                / (m - p) as f64;
            let cov = cov.map(|row| row.map(|c| c * chi2));
            sol = Some(Solution {
                x,
                cov,
                residuals,
                variance: variance.map(|v| v * chi2),
            });
        }
        variance = next;
    }
    sol
}

/// The fitted strains.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Passive layer's isotropic strain.
    pub passive_strain: f64,
    /// Its standard error; None when it was not fitted (no length rows) but taken from the
    /// base profile.
    pub passive_strain_se: Option<f64>,
    /// Active layers' strain along the lines.
    pub active_strain: f64,
    /// Its standard error.
    pub active_strain_se: f64,
    /// Rows used.
    pub rows: Vec<Row>,
    /// One message per row left out, naming its line.
    pub rejected: Vec<String>,
    /// Per row used: measured and fitted radius of the concave face, and measured and fitted
    /// length after the bath (when measured).
    pub residuals: Vec<Residual>,
}

/// A used row beside what the fit says it should have measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    /// Its line in the file.
    pub line: usize,
    /// Its coupon.
    pub coupon: u32,
    /// Measured concave radius.
    pub radius_mm: f64,
    /// Fitted concave radius.
    pub fitted_radius_mm: f64,
    /// Measured mid-thickness strain along the strip.
    pub length_strain: Option<f64>,
    /// Fitted one.
    pub fitted_length_strain: f64,
}

/// The worst equation's externally studentized residual: its miss from the fit of the other
/// rows, over its kind's scatter and the prediction's own uncertainty.
fn worst(eqs: &[Equation], p: usize) -> Option<(usize, f64, f64)> {
    let rows: Vec<usize> = {
        let mut r: Vec<usize> = eqs.iter().map(|e| e.row).collect();
        r.dedup();
        r
    };
    let mut best: Option<(usize, f64, f64)> = None;
    for &row in &rows {
        let rest: Vec<Equation> = eqs.iter().copied().filter(|e| e.row != row).collect();
        let Some(s) = solve(&rest, p) else { continue };
        for e in eqs.iter().filter(|e| e.row == row) {
            let pred = e.a[0] * s.x[0] + e.a[1] * s.x[1];
            let a = e.a;
            let var_pred = a[0] * (s.cov[0][0] * a[0] + s.cov[0][1] * a[1])
                + a[1] * (s.cov[1][0] * a[0] + s.cov[1][1] * a[1]);
            let t = (e.y - pred) / (s.variance[e.kind] + var_pred).sqrt();
            if best.is_none_or(|b| t.abs() > b.1.abs()) {
                best = Some((row, t, e.y - pred));
            }
        }
    }
    best
}

/// Fit the strains to `rows`; `base_passive` is the base profile's passive strain, used
/// when no row measured a length.
pub fn fit(rows: &[Row], base_passive: f64) -> Result<Fit> {
    let mut rows = rows.to_vec();
    let fixed = if rows.iter().any(|r| r.length_strain.is_some()) {
        None
    } else {
        Some(base_passive)
    };
    let p = if fixed.is_some() { 1 } else { 2 };
    let mut rejected = Vec::new();
    // At most a quarter of the rows may be left out, and the rest must still over-determine.
    let max_out = rows.len() / 4;
    while rejected.len() < max_out && rows.len() > p + 2 {
        let eqs = equations(&rows, fixed);
        let Some((i, t, miss)) = worst(&eqs, p) else {
            break;
        };
        if t.abs() <= REJECT_T {
            break;
        }
        let r = rows.remove(i);
        rejected.push(format!(
            "line {} (coupon {}, {} active layer{}) left out: it misses the fit of the other rows by {miss:+.4} in strain, {:.1} standard deviations; measure it again",
            r.line,
            r.coupon,
            r.active_layers,
            if r.active_layers == 1 { "" } else { "s" },
            t.abs()
        ));
    }
    let eqs = equations(&rows, fixed);
    let s = solve(&eqs, p).ok_or_else(|| Error::invalid(
        "MEASURED.csv",
        format!("{} measured rows", rows.len()),
        if fixed.is_some() {
            "at least 2 coupons with a radius".to_string()
        } else {
            "at least 3 measured rows, with lengths after the bath on coupons of at least 2 different layer counts".to_string()
        },
    ))?;
    let (ep, ep_se, ea, ea_se) = match fixed {
        Some(ep) => (ep, None, s.x[0], s.cov[0][0].sqrt()),
        None => (s.x[0], Some(s.cov[0][0].sqrt()), s.x[1], s.cov[1][1].sqrt()),
    };
    let residuals = rows
        .iter()
        .map(|r| {
            let h = r.thickness_mm();
            let k_fit = r.gain_per_mm() * (ep - ea);
            let w = r.passive_weight();
            Residual {
                line: r.line,
                coupon: r.coupon,
                radius_mm: 1.0 / r.kappa_per_mm.unwrap_or(f64::NAN) - 0.5 * h,
                fitted_radius_mm: 1.0 / k_fit - 0.5 * h,
                length_strain: r.length_strain,
                fitted_length_strain: w * ep + (1.0 - w) * ea,
            }
        })
        .collect();
    Ok(Fit {
        passive_strain: ep,
        passive_strain_se: ep_se,
        active_strain: ea,
        active_strain_se: ea_se,
        rows,
        rejected,
        residuals,
    })
}
