//! Transition slopes from sweep rows.
//!
//! For each kappa w of the grid the rows are ordered by X = R t kappa^2; the boundary X_b is
//! the geometric mean of the largest X still faceted and the smallest X above it that is
//! not. Rows whose solve did not converge are left out. A least-squares line through
//! (ln kappa w, ln X_b) gives the slope: the paper predicts 3 for kappa w < 1 (eq. trans1)
//! and 1 for kappa w ~ 1 (eq. trans2). [`model_slope`] gives the transition model's slope
//! through the same kappa w to set beside it, and [`prefactor`] fits the model's constant k
//! (`crate::theory::transitions`).

use super::row::Row;
use crate::theory::transitions::{unit_boundary_x, Regime};

/// A boundary point on the phase plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint {
    /// kappa w of the grid line.
    pub kappa_w: f64,
    /// X_b, the geometric mean of the last faceted X and the next one.
    pub rtk2: f64,
}

/// The converged rows of each kappa w of the grid, ordered by X = R t kappa^2, with the
/// index of the last faceted one (lines without a faceted row are left out).
fn faceted_lines(rows: &[Row]) -> Vec<(f64, Vec<&Row>, usize)> {
    let rows: Vec<&Row> = rows.iter().filter(|r| r.converged).collect();
    let mut kws: Vec<f64> = rows.iter().map(|r| r.kappa_w).collect();
    kws.sort_by(|a, b| a.total_cmp(b));
    kws.dedup();
    kws.into_iter()
        .filter_map(|kw| {
            let mut line: Vec<&Row> = rows.iter().copied().filter(|r| r.kappa_w == kw).collect();
            line.sort_by(|a, b| a.rtk2.total_cmp(&b.rtk2));
            let last_faceted = line.iter().rposition(|r| r.regime == Regime::Faceted)?;
            Some((kw, line, last_faceted))
        })
        .collect()
}

/// The faceted / non-faceted boundary for each kappa w that shows both regimes.
pub fn boundary(rows: &[Row]) -> Vec<BoundaryPoint> {
    faceted_lines(rows)
        .into_iter()
        .filter_map(|(kw, line, i)| {
            let next = line.get(i + 1)?;
            Some(BoundaryPoint {
                kappa_w: kw,
                rtk2: (line[i].rtk2 * next.rtk2).sqrt(),
            })
        })
        .collect()
}

/// A fitted slope and how many boundary points it rests on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeFit {
    /// d ln X_b / d ln kappa w.
    pub slope: f64,
    /// The boundary points the fit rests on.
    pub points: usize,
}

/// Least-squares slope of ln X_b against ln kappa w.
pub fn slope(points: &[BoundaryPoint]) -> Option<SlopeFit> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let xs: Vec<f64> = points.iter().map(|p| p.kappa_w.ln()).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.rtk2.ln()).collect();
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    Some(SlopeFit {
        slope: sxy / sxx,
        points: points.len(),
    })
}

/// The boundary points with `lo <= kappa w < hi`.
pub fn within(points: &[BoundaryPoint], lo: f64, hi: f64) -> Vec<BoundaryPoint> {
    points
        .iter()
        .copied()
        .filter(|p| p.kappa_w >= lo && p.kappa_w < hi)
        .collect()
}

/// Slopes below and above kappa w = `split` (the paper's two laws).
pub fn slopes(rows: &[Row], split: f64) -> (Option<SlopeFit>, Option<SlopeFit>) {
    let b = boundary(rows);
    (
        slope(&within(&b, 0.0, split)),
        slope(&within(&b, split, f64::INFINITY)),
    )
}

/// The transition model's prefactor fitted to boundary points: `k = Y sqrt(f(Y)) / X_b`
/// (see [`crate::theory::transitions`]), the geometric mean over every point. One constant
/// fixes both of the paper's laws (eq. trans1 and eq. trans2), so points on either side of
/// kappa w = 1 inform it.
pub fn prefactor(points: &[BoundaryPoint]) -> Option<f64> {
    if points.is_empty() {
        return None;
    }
    let logs: f64 = points
        .iter()
        .map(|p| (unit_boundary_x(p.kappa_w) / p.rtk2).ln())
        .sum();
    Some((logs / points.len() as f64).exp())
}

/// The slope the transition model predicts through the same kappa w as `points` (the
/// least-squares slope of its X_b there), to set beside the measured [`slope`].
pub fn model_slope(points: &[BoundaryPoint]) -> Option<SlopeFit> {
    // k scales every X_b alike, so it drops out of the slope.
    let model: Vec<BoundaryPoint> = points
        .iter()
        .map(|p| BoundaryPoint {
            kappa_w: p.kappa_w,
            rtk2: unit_boundary_x(p.kappa_w),
        })
        .collect();
    slope(&model)
}

/// The intermediate band's width factor: for each kappa w, `X_t / X_b` between the faceted
/// boundary X_b (see [`boundary`]) and the geometric mean of the smallest toroidal X above
/// it and the X before that; geometric mean over kappa w.
pub fn band(rows: &[Row]) -> Option<f64> {
    let mut logs = Vec::new();
    for (_, line, i) in faceted_lines(rows) {
        if let Some(j) = line[i + 1..]
            .iter()
            .position(|r| r.regime == Regime::Toroidal)
        {
            let j = i + 1 + j;
            if j > i + 1 {
                let xb = (line[i].rtk2 * line[i + 1].rtk2).sqrt();
                let xt = (line[j - 1].rtk2 * line[j].rtk2).sqrt();
                logs.push((xt / xb).ln());
            } else {
                logs.push(0.0);
            }
        }
    }
    if logs.is_empty() {
        None
    } else {
        Some((logs.iter().sum::<f64>() / logs.len() as f64).exp())
    }
}
