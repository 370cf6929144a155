//! Regime from the solved shape itself (the paper's Fig. 2a categories).
//!
//! Faceted ribbons are piecewise tubular: bending energy concentrates at the corners between
//! sections (Fig. 4d), so the bending-energy density profile along theta has sharp peaks.
//! Toroidal ribbons bend smoothly: the profile is flat (up to the ends of an arc). We bin the
//! per-face bending density along theta, find peaks that stand well above the profile's
//! median, and call the shape
//! - toroidal: no corner;
//! - faceted: corners, and the stretching energy is small beside the bending energy
//!   (`U_S <= FACETED_STRETCH_RATIO U_B`): the paper's polygons have "stretching energy
//!   density vanishing almost everywhere", only at the corners;
//! - intermediate: localised defects on a shape that still stretches (an overcurved torus
//!   with defects, or edge wrinkles), or a closed ring with fewer than three corners (no
//!   polygon of straight tubes); it has no tubular sections, so `facets` is None.
//!
//! Corners closer than `min_separation_rad` are one corner (non-maximum suppression, the
//! highest kept): the caller passes a fraction of the facet angle theta_c (eq. theta).

use crate::theory::transitions::Regime;

/// Per-face data the classifier needs.
#[derive(Debug, Clone, Copy)]
pub struct FaceSample {
    /// theta coordinate of the face centroid (rad), in [-theta0/2, theta0/2] or [0, 2 pi).
    pub theta_rad: f64,
    /// Reference area of the face (mm^2).
    pub area_mm2: f64,
    /// Bending energy density (any consistent unit).
    pub bending_density: f64,
}

/// What the classifier found.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The regime the energy split and the bending profile say.
    pub regime: Regime,
    /// Number of tubular sections (None when toroidal).
    pub facets: Option<usize>,
    /// theta of each corner (rad).
    pub corners_rad: Vec<f64>,
    /// Area-weighted bending density per theta bin (for plots).
    pub profile: Vec<f64>,
}

/// A peak must exceed the median bin by this factor to be a corner.
pub const PEAK_RATIO: f64 = 3.0;

/// Faceted shapes have U_S below this fraction of U_B. Measured: the R/w = 5 ring with
/// t/w = 0.005, kappa w = pi (a clean hexagon) has U_S/U_B = 0.11; a half-ring R/w = 10,
/// t/w = 0.004, kappa w = 0.5 with 14 small edge defects and lambda = 1.005 has 0.64.
pub const FACETED_STRETCH_RATIO: f64 = 0.3;

/// Classify a solved ribbon on `bins` equal theta bins.
///
/// `span_rad` is theta0 (arc) or 2 pi (ring); `theta_min_rad` is where the span starts;
/// `bins` the number of theta bins (use about the mesh's theta resolution);
/// `stretching`/`bending` are the total energy parts; corners closer than
/// `min_separation_rad` merge.
#[allow(clippy::too_many_arguments)]
pub fn classify(
    faces: &[FaceSample],
    theta_min_rad: f64,
    span_rad: f64,
    closed: bool,
    bins: usize,
    stretching: f64,
    bending: f64,
    min_separation_rad: f64,
) -> Classification {
    let bins = bins.max(8);
    let edges: Vec<f64> = (0..=bins)
        .map(|i| theta_min_rad + i as f64 / bins as f64 * span_rad)
        .collect();
    let centres: Vec<f64> = (0..bins)
        .map(|i| theta_min_rad + (i as f64 + 0.5) / bins as f64 * span_rad)
        .collect();
    let bin_of = |th: f64| {
        let mut x = (th - theta_min_rad) / span_rad;
        if closed {
            x = x.rem_euclid(1.0);
        }
        ((x * bins as f64).floor() as isize).clamp(0, bins as isize - 1) as usize
    };
    let split = Split {
        stretching,
        bending,
        min_separation_rad,
    };
    classify_bins(faces, &edges, &centres, closed, &bin_of, split)
}

/// Classify on the bins a graded mesh's own columns make: `edges` are the sorted column
/// boundaries in theta (a ring's last edge is its first plus 2 pi). Columns of unequal
/// widths are compared by their density, and the median is weighted by width, so the many
/// narrow columns around a corner do not raise it.
pub fn classify_columns(
    faces: &[FaceSample],
    edges: &[f64],
    closed: bool,
    stretching: f64,
    bending: f64,
    min_separation_rad: f64,
) -> Classification {
    let bins = edges.len().saturating_sub(1).max(1);
    let centres: Vec<f64> = edges.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let (lo, span) = (edges[0], edges[edges.len() - 1] - edges[0]);
    let bin_of = |th: f64| {
        let x = if closed {
            lo + (th - lo).rem_euclid(span)
        } else {
            th
        };
        edges
            .partition_point(|&e| e <= x)
            .saturating_sub(1)
            .min(bins - 1)
    };
    let split = Split {
        stretching,
        bending,
        min_separation_rad,
    };
    classify_bins(faces, edges, &centres, closed, &bin_of, split)
}

/// The energy split and the corner merge distance.
#[derive(Clone, Copy)]
struct Split {
    stretching: f64,
    bending: f64,
    min_separation_rad: f64,
}

/// The value below which half the total weight lies (the upper median for equal weights).
fn weighted_median(values: &[f64], weights: &[f64]) -> f64 {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let total: f64 = weights.iter().sum();
    let mut cum = 0.0;
    for &i in &order {
        cum += weights[i];
        if cum > 0.5 * total * (1.0 + 1e-12) {
            return values[i];
        }
    }
    order.last().map_or(0.0, |&i| values[i])
}

fn classify_bins(
    faces: &[FaceSample],
    edges: &[f64],
    centres: &[f64],
    closed: bool,
    bin_of: &dyn Fn(f64) -> usize,
    split: Split,
) -> Classification {
    let bins = centres.len();
    let mut wsum = vec![0.0; bins];
    let mut asum = vec![0.0; bins];
    for f in faces {
        let k = bin_of(f.theta_rad);
        wsum[k] += f.bending_density * f.area_mm2;
        asum[k] += f.area_mm2;
    }
    let profile: Vec<f64> = wsum
        .iter()
        .zip(&asum)
        .map(|(w, a)| if *a > 0.0 { w / a } else { 0.0 })
        .collect();
    let widths: Vec<f64> = edges.windows(2).map(|w| w[1] - w[0]).collect();
    let median = weighted_median(&profile, &widths);
    let peak_floor = PEAK_RATIO * median.max(1e-300);
    // An arc's free ends carry their own boundary layer: ignore peaks within a fortieth of
    // the span (at least one equal bin) of either end.
    let (lo, hi) = (edges[0], edges[bins]);
    let guard = if closed {
        0.0
    } else {
        ((bins / 40).max(1)) as f64 * (hi - lo) / bins as f64
    };
    let at = |i: isize| -> f64 {
        if closed {
            profile[i.rem_euclid(bins as isize) as usize]
        } else if i < 0 || i >= bins as isize {
            f64::NEG_INFINITY
        } else {
            profile[i as usize]
        }
    };
    let mut corners = Vec::new();
    for (i, &v) in profile.iter().enumerate() {
        if !closed && (centres[i] - lo < guard || hi - centres[i] < guard) {
            continue;
        }
        let ii = i as isize;
        // A strict maximum over a +-2 bin window (ties broken towards the lower index).
        let is_max = (-2..=2isize).filter(|d| *d != 0).all(|d| {
            if d < 0 {
                v >= at(ii + d)
            } else {
                v > at(ii + d)
            }
        });
        if v > peak_floor && is_max {
            corners.push((v, centres[i]));
        }
    }
    let Split {
        stretching,
        bending,
        min_separation_rad,
    } = split;
    // Non-maximum suppression: keep the highest of corners closer than the separation.
    corners.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.total_cmp(&b.1)));
    let mut kept: Vec<f64> = Vec::new();
    for (_, t) in corners {
        let near = kept.iter().any(|k| {
            let mut d = (t - k).abs();
            if closed {
                d = d.min(std::f64::consts::TAU - d);
            }
            d < min_separation_rad
        });
        if !near {
            kept.push(t);
        }
    }
    kept.sort_by(|a, b| a.total_cmp(b));
    let corners = kept;
    if corners.is_empty() {
        return Classification {
            regime: Regime::Toroidal,
            facets: None,
            corners_rad: corners,
            profile,
        };
    }
    let sections = if closed {
        corners.len()
    } else {
        corners.len() + 1
    };
    // Straight tubes close into a ring only as a polygon of three or more: one or two
    // corners on a ring are defects of a curved shape, not a polygon's.
    let polygon = !closed || corners.len() >= 3;
    let faceted = polygon && stretching <= FACETED_STRETCH_RATIO * bending;
    Classification {
        regime: if faceted {
            Regime::Faceted
        } else {
            Regime::Intermediate
        },
        facets: faceted.then_some(sections),
        corners_rad: corners,
        profile,
    }
}
