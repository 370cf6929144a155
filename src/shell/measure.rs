//! Measurements of the actuated shape: overcurvature, the midline's best-fit circle,
//! cross-section curvature and tube radius, facets and a faceted ring's circumradius.

use super::model::Model;
use nalgebra::{Matrix3, Vector3};

/// A circle fitted to points in space: its centre, radius and the signed angle the points
/// sweep around it in order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// The centre, in the points' frame.
    pub centre: [f64; 3],
    /// The radius.
    pub radius: f64,
    /// The sum of the angle increments between consecutive points (radians, >= 0): correct
    /// past pi, unlike the angle between the end points.
    pub swept_rad: f64,
}

/// The best-fit circle of `points` taken in order: the plane is the points' principal plane,
/// the circle in it an algebraic (Kasa) least-squares fit. `None` for fewer than three
/// points or collinear ones.
pub fn fit_circle(points: &[[f64; 3]]) -> Option<Circle> {
    plane_fit(points).filter(|c| c.radius.is_finite())
}

/// [`fit_circle`] without the check on the radius (the swept angle alone stays meaningful
/// when round-off makes the fitted radius imaginary).
fn plane_fit(points: &[[f64; 3]]) -> Option<Circle> {
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold(Vector3::zeros(), |m, p| m + Vector3::from(*p))
        / n;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = Vector3::from(*p) - mean;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let (ex, ey) = (
        eig.eigenvectors.column(order[0]),
        eig.eigenvectors.column(order[1]),
    );
    let xy: Vec<[f64; 2]> = points
        .iter()
        .map(|p| {
            let d = Vector3::from(*p) - mean;
            [d.dot(&ex), d.dot(&ey)]
        })
        .collect();
    // Kasa fit: x^2 + y^2 + D x + E y + F = 0 in least squares.
    let mut m = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for &[x, y] in &xy {
        let row = Vector3::new(x, y, 1.0);
        m += row * row.transpose();
        rhs += row * (-(x * x + y * y));
    }
    let sol = m.lu().solve(&rhs)?;
    let (cx, cy) = (-0.5 * sol[0], -0.5 * sol[1]);
    let radius = (cx * cx + cy * cy - sol[2]).sqrt();
    let mut total = 0.0;
    let mut prev = (xy[0][1] - cy).atan2(xy[0][0] - cx);
    for &[x, y] in &xy[1..] {
        let a = (y - cy).atan2(x - cx);
        let mut d = a - prev;
        while d > std::f64::consts::PI {
            d -= std::f64::consts::TAU;
        }
        while d < -std::f64::consts::PI {
            d += std::f64::consts::TAU;
        }
        total += d;
        prev = a;
    }
    let c = mean + ex * cx + ey * cy;
    let circle = Circle {
        centre: [c[0], c[1], c[2]],
        radius,
        swept_rad: total.abs(),
    };
    total.is_finite().then_some(circle)
}

/// The overcurvature lambda of an open ribbon: the angle its midline (the vertex row u = 0)
/// sweeps around the centre of its best-fit circle ([`fit_circle`]), divided by the
/// reference opening theta0. (The polyline's turning angle alone would be short by
/// (N-1)/N.)
pub fn overcurvature(points: &[[f64; 3]], theta0_rad: f64) -> Option<f64> {
    let l = plane_fit(points)?.swept_rad / theta0_rad;
    l.is_finite().then_some(l)
}

/// The actuated midline of a solved mesh: the vertices of the row nearest u = 0, in order
/// of theta, as (theta, position) pairs.
pub fn actuated_midline(coords: &[[f64; 2]], positions: &[[f64; 3]]) -> Vec<(f64, [f64; 3])> {
    let u0 = coords
        .iter()
        .map(|c| c[0].abs())
        .fold(f64::INFINITY, f64::min);
    // Rows are exact multiples of the grid spacing; a tolerance far below it picks one row,
    // the one at -u0 when no row lies on u = 0 ([`midline`] takes the same).
    let tol = 1e-9 * (1.0 + u0);
    let mut mid: Vec<(f64, [f64; 3])> = coords
        .iter()
        .zip(positions)
        .filter(|(c, _)| (c[0] + u0).abs() <= tol)
        .map(|(c, p)| (c[1], *p))
        .collect();
    mid.sort_by(|a, b| a.0.total_cmp(&b.0));
    mid
}

/// The tube radius of the cross-section: 1 / |its mean curvature| (eq. curvatures: the
/// toroidal cross-section is an arc of curvature kappa). `None` for a flat cross-section.
pub fn tube_radius_mm(cross_section_curvature_per_mm: f64) -> Option<f64> {
    let r = 1.0 / cross_section_curvature_per_mm.abs();
    r.is_finite().then_some(r)
}

/// The circumradius of a faceted ring: the mean distance from the midline's centroid to
/// its corners, each corner being the midline vertex nearest its angle `corners_rad` (the
/// reference theta of the corner, taken modulo 2 pi). `midline` holds (theta, position)
/// pairs of the closed midline ([`actuated_midline`]). `None` without corners.
pub fn circumradius_mm(midline: &[(f64, [f64; 3])], corners_rad: &[f64]) -> Option<f64> {
    if midline.is_empty() || corners_rad.is_empty() {
        return None;
    }
    let n = midline.len() as f64;
    let c = midline.iter().fold([0.0; 3], |a, (_, p)| {
        [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]
    });
    let tau = std::f64::consts::TAU;
    let gap = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(tau);
        d.min(tau - d)
    };
    let mut sum = 0.0;
    for &corner in corners_rad {
        let (_, p) = midline
            .iter()
            .min_by(|a, b| gap(a.0, corner).total_cmp(&gap(b.0, corner)))?;
        let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
        sum += (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    }
    Some(sum / corners_rad.len() as f64)
}

/// The midline vertices (row u = 0) in order along the ribbon.
pub fn midline(model: &Model, q: &[f64]) -> Vec<[f64; 3]> {
    let m = &model.mesh;
    let i = (m.nu - 1) / 2;
    (0..m.nt)
        .map(|j| {
            let v = m.vertex(i, j);
            [q[3 * v], q[3 * v + 1], q[3 * v + 2]]
        })
        .collect()
}

/// The reference-area-weighted mean normal curvature across the width, b(d_u, d_u) /
/// a(d_u, d_u): the curvature of the cross-section (kappa for the toroidal shape, eq.
/// curvatures). `ab` holds each face's (a, b) in its (e1, e2) basis.
pub(crate) fn cross_section_curvature(model: &Model, ab: &[([f64; 3], [f64; 3])]) -> f64 {
    let m = &model.mesh;
    let (mut num, mut den) = (0.0, 0.0);
    for (f, (a, b)) in ab.iter().enumerate() {
        let [v0, v1, v2] = m.faces[f];
        let (c0, c1, c2) = (m.coords[v0], m.coords[v1], m.coords[v2]);
        // Coordinates of e1, e2: J = [[du1, du2], [ds1, ds2]]; d_u = J^-1 (1, 0).
        let (du1, du2) = (c1[0] - c0[0], c2[0] - c0[0]);
        let (ds1, ds2) = (c1[1] - c0[1], c2[1] - c0[1]);
        let det = du1 * ds2 - du2 * ds1;
        let c = [ds2 / det, -ds1 / det];
        let form =
            |t: &[f64; 3]| c[0] * c[0] * t[0] + 2.0 * c[0] * c[1] * t[1] + c[1] * c[1] * t[2];
        let w = model.refs[f].weight;
        num += w * form(b) / form(a);
        den += w;
    }
    num / den
}

/// Facet count from the bending energy density along the ribbon. Faces are binned into
/// their column of grid cells; a column is a corner when its mean bending density is a
/// local maximum and exceeds three times the median column density (the toroidal shape's
/// density is nearly uniform along the ribbon, so it has none). Columns within two of an
/// arc's ends are ignored (free ends carry edge effects). Tubular sections = corners + 1
/// for an arc, = corners for a ring; `None` without corners.
pub fn facets(model: &Model, bending_density: &[f64]) -> Option<usize> {
    let m = &model.mesh;
    let ncols = m.faces.len() / (2 * (m.nu - 1));
    let mut sum = vec![0.0; ncols];
    let mut cnt = vec![0usize; ncols];
    for (f, &d) in bending_density.iter().enumerate() {
        let col = f / (2 * (m.nu - 1));
        sum[col] += d;
        cnt[col] += 1;
    }
    let dens: Vec<f64> = sum
        .iter()
        .zip(&cnt)
        .map(|(s, &c)| s / c.max(1) as f64)
        .collect();
    let mut sorted = dens.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let at = |k: isize| -> f64 {
        if m.closed {
            dens[k.rem_euclid(ncols as isize) as usize]
        } else if k < 0 || k >= ncols as isize {
            f64::NEG_INFINITY
        } else {
            dens[k as usize]
        }
    };
    let mut corners = 0;
    for k in 0..ncols as isize {
        if !m.closed && (k < 2 || k >= ncols as isize - 2) {
            continue;
        }
        let d = at(k);
        if d > 3.0 * median && d > at(k - 1) && d >= at(k + 1) {
            corners += 1;
        }
    }
    match (corners, m.closed) {
        (0, _) => None,
        (c, true) => Some(c),
        (c, false) => Some(c + 1),
    }
}
