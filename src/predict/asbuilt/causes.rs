//! Which features of the toolpaths move the as-built shape, and the summary lines.
//!
//! The curvature field's share of the lambda change is split between the edge bands and
//! the interior in proportion to their part of the change of the width-mean kappa (lambda
//! follows the mean kappa to first order, eq. lambda); the in-plane shrink's share is what
//! the second solve adds to the first. On the latex route the whole curvature change is the
//! slits' kerf (the strips are as long as the plan's and the sheets uncut otherwise).
//! What varies along the ribbon (an arc's ends, a ring's seam, a gap) leaves the width-mean
//! kappa as it is to first order, so it gets no share of its own: it is described from the
//! cells, and its effect is in the curvature field's column.

use super::{AsBuilt, Band, Cells, Shape};
use crate::shell::Problem;
use crate::spec::Route;

/// One cause, its estimated share of the relative lambda change (None for a ring), and
/// its share of the relative change of the mean kappa.
struct Cause {
    text: String,
    lambda: Option<f64>,
    weight: f64,
}

fn area(b: &Band) -> f64 {
    b.r_mm[1] * b.r_mm[1] - b.r_mm[0] * b.r_mm[0]
}

fn mean_active(b: &Band) -> f64 {
    let n = b.active_volume.len().max(1) as f64;
    b.active_volume.iter().sum::<f64>() / n
}

/// The bands' area-weighted kappa change over the nominal kappa.
fn kappa_share(a: &AsBuilt, bands: &[Band]) -> f64 {
    let total: f64 = a.bands.iter().map(area).sum();
    bands
        .iter()
        .map(|b| (b.kappa_per_mm - a.nominal_kappa_per_mm) * area(b))
        .sum::<f64>()
        / (total * a.nominal_kappa_per_mm)
}

/// The causes, largest estimated effect first.
pub(super) fn list(a: &AsBuilt, problem: &Problem, route: Route) -> Vec<String> {
    let mut out = if route == Route::Cut {
        vec![kerf(a)]
    } else {
        toolpaths(a)
    };
    out.push(shrink(a, problem, route));
    let size = |c: &Cause| c.lambda.unwrap_or(c.weight).abs();
    out.sort_by(|x, y| size(y).total_cmp(&size(x)));
    let mut lines: Vec<String> = out
        .into_iter()
        .map(|c| match c.lambda {
            Some(l) => format!("{}: lambda {:+.2}%", c.text, 100.0 * l),
            None => format!("{}: mean kappa {:+.2}%", c.text, 100.0 * c.weight),
        })
        .collect();
    lines.extend(along(&a.cells, problem));
    lines
}

/// What varies along the ribbon: the end bins of an arc against the rest, and the bin
/// whose width-mean kappa strays furthest from the cells' mean (a seam, a gap).
fn along(c: &Cells, problem: &Problem) -> Option<String> {
    let (n, m) = (c.n_r, c.n_theta);
    if m < 3 || n == 0 {
        return None;
    }
    // Width means per bin, each band weighted by its area (~ its radius).
    let r = |j: usize| c.r_mm[0] + (j as f64 + 0.5) * (c.r_mm[1] - c.r_mm[0]) / n as f64;
    let total: f64 = (0..n).map(r).sum();
    let bin_mean = |k: usize, v: &dyn Fn(usize) -> f64| {
        (0..n).map(|j| r(j) * v(c.index(j, k))).sum::<f64>() / total
    };
    let kappa: Vec<f64> = (0..m)
        .map(|k| bin_mean(k, &|i| c.kappa_per_mm[i]))
        .collect();
    let active: Vec<f64> = (0..m).map(|k| bin_mean(k, &|i| c.mean_active(i))).collect();
    let mean = kappa.iter().sum::<f64>() / m as f64;
    let bin_deg = (c.theta_rad[1] - c.theta_rad[0]).to_degrees() / m as f64;
    let theta_deg = |k: usize| c.theta_rad[0].to_degrees() + (k as f64 + 0.5) * bin_deg;
    let inside = if problem.span.is_closed() {
        0..m
    } else {
        1..m - 1
    };
    let worst = inside
        .clone()
        .max_by(|&x, &y| (kappa[x] - mean).abs().total_cmp(&(kappa[y] - mean).abs()))?;
    let spread = |v: &[f64]| {
        let v = &v[inside.clone()];
        [
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    };
    let [a_lo, a_hi] = spread(&active);
    let ends = if problem.span.is_closed() {
        String::new()
    } else {
        format!(
            "the end bins hold {:.2} and {:.2} of each active layer (kappa {:.4} and {:.4} /mm), ",
            active[0],
            active[m - 1],
            kappa[0],
            kappa[m - 1]
        )
    };
    Some(format!(
        "along the ribbon ({m} bins of {bin_deg:.2} deg): {ends}{} hold {a_lo:.3} .. {a_hi:.3}, kappa furthest from the mean at theta {:+.1} deg ({:+.2}%): in the curvature field's column",
        if problem.span.is_closed() {
            "the bins"
        } else {
            "the other bins"
        },
        theta_deg(worst),
        100.0 * (kappa[worst] / mean - 1.0)
    ))
}

/// The latex route's slits: their kerf narrows the strips, most at the inner edge.
fn kerf(a: &AsBuilt) -> Cause {
    let removed = |b: Option<&Band>| 1.0 - b.map_or(1.0, mean_active);
    let (first, last) = (a.bands.first(), a.bands.last());
    let k = |b: Option<&Band>| b.map_or(0.0, |b| b.kappa_per_mm);
    Cause {
        text: format!(
            "the slits' kerf removes {:.1}% of the active sheet at the inner edge and {:.1}% at the outer (the narrower strips stretch more, a thinner share pulls): kappa {:.4} (inner) to {:.4} (outer) /mm",
            100.0 * removed(first),
            100.0 * removed(last),
            k(first),
            k(last)
        ),
        lambda: a.overcurvature_change_curvature,
        weight: kappa_share(a, &a.bands),
    }
}

/// The print route's toolpaths: the edge bands and the interior.
fn toolpaths(a: &AsBuilt) -> Vec<Cause> {
    let n = a.bands.len();
    let (edges, interior) = if n >= 3 {
        (
            vec![a.bands[0].clone(), a.bands[n - 1].clone()],
            &a.bands[1..n - 1],
        )
    } else {
        (Vec::new(), &a.bands[..])
    };
    let k_total = kappa_share(a, &a.bands);
    let split = |w: f64| {
        a.overcurvature_change_curvature.map(|c| {
            if k_total.abs() > 1e-12 {
                c * w / k_total
            } else {
                0.0
            }
        })
    };
    let mut out = Vec::new();
    if n >= 3 {
        let w = kappa_share(a, &edges);
        out.push(Cause {
            text: format!(
                "the active beads stop short of the edges: the edge bands hold {:.2} and {:.2} of each active layer, kappa {:.4} and {:.4} /mm",
                mean_active(&edges[0]),
                mean_active(&edges[1]),
                edges[0].kappa_per_mm,
                edges[1].kappa_per_mm
            ),
            lambda: split(w),
            weight: w,
        });
    }
    let inner = interior;
    if let (Some(first), Some(last)) = (inner.first(), inner.last()) {
        let w = kappa_share(a, inner);
        let passive = inner.iter().map(|b| b.passive_volume);
        out.push(Cause {
            text: format!(
                "inside the edges the active layers lay {:.3} (inner) to {:.3} (outer) of a layer, the passive layer {:.3} to {:.3}, the lines' radial alignment is at least {:.4}",
                mean_active(first),
                mean_active(last),
                passive.clone().fold(f64::INFINITY, f64::min),
                passive.fold(f64::NEG_INFINITY, f64::max),
                inner
                    .iter()
                    .map(|b| b.radial_alignment)
                    .fold(f64::INFINITY, f64::min)
            ),
            lambda: split(w),
            weight: w,
        });
    }
    out
}

/// The in-plane shrink: radial and hoop shrink differ, so the flat midline turns by
/// `(1 + e_h) / (1 + e_r)` x theta0 (a ring gains that excess over 2 pi).
fn shrink(a: &AsBuilt, problem: &Problem, route: Route) -> Cause {
    let [er, eh] = a.in_plane_strain;
    let turn = (1.0 + eh) / (1.0 + er);
    let excess = (turn - 1.0) * problem.span.angle_rad().to_degrees();
    let lambda = a
        .overcurvature_change
        .zip(a.overcurvature_change_curvature)
        .map(|(f, c)| f - c);
    Cause {
        text: format!(
            "the mid-surface shrinks {:.2}% radially and {:.2}% along the ribbon ({}): the flat midline turns {turn:.4} x its angle, {excess:+.2} deg{}",
            -100.0 * er,
            0.0 - 100.0 * eh,
            if route == Route::Cut {
                "the released strips pull the passive sheet in along r only"
            } else {
                "the active lines shrink along themselves"
            },
            if problem.span.is_closed() {
                " of angular excess"
            } else {
                ""
            }
        ),
        lambda,
        weight: 0.0,
    }
}

fn shape_text(s: &Shape) -> (String, String, String) {
    (
        s.overcurvature.map_or("-".into(), |l| format!("{l:.4}")),
        s.facets.map_or("-".into(), |n| n.to_string()),
        s.regime.to_string(),
    )
}

fn pct(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| format!(" ({:+.2}%)", 100.0 * v))
}

/// The summary lines: the fields used, the three shapes, the causes.
pub(super) fn lines(a: &AsBuilt) -> Vec<String> {
    let band_mm = a.bands.first().map_or(0.0, |b| b.r_mm[1] - b.r_mm[0]);
    let (nl, nf, nr) = shape_text(&a.nominal);
    let (cl, cf, cr) = shape_text(&a.curvature_only);
    let (fl, ff, fr) = shape_text(&a.shape);
    let mut v = vec![
        format!(
            "as built ({}, {} bands of {band_mm:.2} mm{}): kappa {:.4} .. {:.4} /mm, width mean {:.4} (nominal {:.4}, {:+.2}%)",
            a.source,
            a.bands.len(),
            match a.cells.n_theta {
                1 => String::new(),
                n => format!(" x {n} bins along"),
            },
            a.kappa_per_mm[0],
            a.kappa_per_mm[1],
            a.kappa_mean_per_mm,
            a.nominal_kappa_per_mm,
            100.0 * (a.kappa_mean_per_mm / a.nominal_kappa_per_mm - 1.0)
        ),
        format!(
            "  lambda: nominal / curvature field / with in-plane shrink: {nl} / {cl}{} / {fl}{}",
            pct(a.overcurvature_change_curvature),
            pct(a.overcurvature_change)
        ),
        format!("  facets {nf} / {cf} / {ff}; regime {nr} / {cr} / {fr}"),
    ];
    v.extend(a.causes.iter().map(|c| format!("  cause: {c}")));
    v
}
