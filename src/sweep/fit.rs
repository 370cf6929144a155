//! Transition slopes from sweep rows.
//!
//! For each kappa w of the grid the rows are ordered by X = R t kappa^2; the boundary X_b is
//! the geometric mean of the largest X still faceted and the smallest X above it that is
//! not. Rows whose solve did not converge are left out. A least-squares line through (ln kappa w, ln X_b) gives the slope: the paper
//! predicts 3 for kappa w < 1 (eq. trans1) and 1 for kappa w ~ 1 (eq. trans2).

use super::row::Row;

/// A boundary point on the phase plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryPoint {
    pub kappa_w: f64,
    pub rtk2: f64,
}

/// The faceted / non-faceted boundary for each kappa w that shows both regimes.
pub fn boundary(rows: &[Row]) -> Vec<BoundaryPoint> {
    let rows: Vec<Row> = rows.iter().filter(|r| r.converged).cloned().collect();
    let rows = &rows[..];
    let mut kws: Vec<f64> = rows.iter().map(|r| r.kappa_w).collect();
    kws.sort_by(|a, b| a.total_cmp(b));
    kws.dedup();
    let mut out = Vec::new();
    for kw in kws {
        let mut line: Vec<&Row> = rows.iter().filter(|r| r.kappa_w == kw).collect();
        line.sort_by(|a, b| a.rtk2.total_cmp(&b.rtk2));
        let last_faceted = line.iter().rposition(|r| r.regime == "faceted");
        if let Some(i) = last_faceted {
            if let Some(next) = line.get(i + 1) {
                out.push(BoundaryPoint {
                    kappa_w: kw,
                    rtk2: (line[i].rtk2 * next.rtk2).sqrt(),
                });
            }
        }
    }
    out
}

/// A fitted slope and how many boundary points it rests on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeFit {
    pub slope: f64,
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

/// Slopes below and above kappa w = `split` (the paper's two laws).
pub fn slopes(rows: &[Row], split: f64) -> (Option<SlopeFit>, Option<SlopeFit>) {
    let b = boundary(rows);
    let lo: Vec<BoundaryPoint> = b.iter().copied().filter(|p| p.kappa_w < split).collect();
    let hi: Vec<BoundaryPoint> = b.iter().copied().filter(|p| p.kappa_w >= split).collect();
    (slope(&lo), slope(&hi))
}

/// Prefactors of the transition laws fitted to boundary points: `c1 = (Y^3 / X_b)^(1/3)`,
/// the geometric mean over kappa w < `split` (eq. trans1), and `c2 = Y / X_b`, the smallest
/// over kappa w >= `split` (eq. trans2). The regime model's boundary is
/// `min((Y / c1)^3, Y / c2)`, so the smallest c2 is the one whose slope-1 branch undercuts no
/// measured point: where the sweep still follows slope 3 above kappa w = 1 (the solver's
/// half-rings do, up to kappa w = 2), a mean would move the boundary below the measurements.
pub fn prefactors(points: &[BoundaryPoint], split: f64) -> (Option<f64>, Option<f64>) {
    let gmean = |v: Vec<f64>| {
        if v.is_empty() {
            None
        } else {
            Some((v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp())
        }
    };
    let c1 = gmean(
        points
            .iter()
            .filter(|p| p.kappa_w < split)
            .map(|p| (p.kappa_w.powi(3) / p.rtk2).cbrt())
            .collect(),
    );
    let c2 = points
        .iter()
        .filter(|p| p.kappa_w >= split)
        .map(|p| p.kappa_w / p.rtk2)
        .reduce(f64::min);
    (c1, c2)
}

/// The intermediate band's width factor: for each kappa w, `X_t / X_b` between the faceted
/// boundary X_b (see [`boundary`]) and the geometric mean of the smallest toroidal X above
/// it and the X before that; geometric mean over kappa w.
pub fn band(rows: &[Row]) -> Option<f64> {
    let rows: Vec<Row> = rows.iter().filter(|r| r.converged).cloned().collect();
    let rows = &rows[..];
    let mut kws: Vec<f64> = rows.iter().map(|r| r.kappa_w).collect();
    kws.sort_by(|a, b| a.total_cmp(b));
    kws.dedup();
    let mut logs = Vec::new();
    for kw in kws {
        let mut line: Vec<&Row> = rows.iter().filter(|r| r.kappa_w == kw).collect();
        line.sort_by(|a, b| a.rtk2.total_cmp(&b.rtk2));
        if let Some(i) = line.iter().rposition(|r| r.regime == "faceted") {
            if let Some(j) = line[i + 1..].iter().position(|r| r.regime == "toroidal") {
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
    }
    if logs.is_empty() {
        None
    } else {
        Some((logs.iter().sum::<f64>() / logs.len() as f64).exp())
    }
}
