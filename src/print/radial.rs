//! The active layers: straight radial lines across the width, which shrink along their length
//! on actuation and so program the radial reference curvature kappa (Materials and Methods,
//! "Shape memory 3D-printed PLA"). Consecutive lines alternate direction, so the nozzle only
//! steps one line pitch along the edge between them.
//!
//! The pitch between lines at radius r is r dtheta, and each bead's width follows it, within
//! the printer's [narrowest, widest] bead. One fan of lines, pitched `s` at the mid radius, is
//! used while its pitch stays in that range from edge to edge (r_out/r_in up to about the
//! ratio of the widest to the narrowest spacing, R/w down to ~1.5). Past that the base fan is
//! pitched `s` at the inner edge and shorter lines start further out, one at a time — the k-th
//! at the radius where the number of lines crossing that radius, theta0 r / s, reaches
//! N0 + k - 1/2, but not before the gap it halves is twice the narrowest spacing — splitting
//! gaps in bit-reversed order so that the added lines spread evenly over the arc.

use super::path::{Layer, Role, Stroke};
use super::sector::Sector;
use crate::geom::Point;

/// One fan is kept, whatever the width range, while its pitch departs from `s` by at most
/// this fraction (+-w / 2R).
const MAX_FAN_DEVIATION: f64 = 0.12;

/// Largest radial length of one bead segment, relative to its radius: the cell width r dtheta
/// then changes by at most this fraction along a segment of constant width.
const MAX_SEGMENT_RELATIVE: f64 = 0.02;

/// One radial line: angle, and radial extent (the bead runs from `r_start` to the outer edge).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialLine {
    /// Its angle, from +x.
    pub theta_rad: f64,
    /// Where the bead starts (the inner edge, or further out for an added line).
    pub r_start_mm: f64,
}

/// Indices 0..n in bit-reversed order (van der Corput): spreads successive picks evenly.
fn spread_order(n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let bits = usize::BITS - (n - 1).leading_zeros();
    let mut idx: Vec<usize> = (0..(1usize << bits))
        .map(|i| {
            if bits == 0 {
                0
            } else {
                i.reverse_bits() >> (usize::BITS - bits)
            }
        })
        .filter(|&i| i < n)
        .collect();
    idx.dedup();
    idx
}

/// The lines of one active layer for nominal flow spacing `s`, sorted by angle, with every
/// gap between neighbouring lines in `range` = (narrowest, widest) spacing where it can be.
///
/// One fan of straight lines is used whenever some number of lines keeps the gaps, which
/// grow as r, in `range` from the inner to the outer edge: its bead widths then vary
/// smoothly and no bead starts inside the part. For a ribbon too wide for that, shorter lines
/// are added: each one halves the gap it starts in, so it starts no further in than where that
/// gap has reached twice the narrowest spacing.
pub fn radial_lines(sector: &Sector, s: f64, range: (f64, f64)) -> Vec<RadialLine> {
    let (r_in, r_out, r_mid) = (sector.r_in_mm, sector.r_out_mm, sector.mid_radius_mm());
    let theta0 = sector.opening_rad;
    let t_min = sector.start_rad;
    let (lo, hi) = range;
    let n_nominal = ((theta0 * r_mid / s).round() as usize).max(1);
    let (n_min, n_max) = (
        (theta0 * r_out / hi).ceil() as usize,
        (theta0 * r_in / lo).floor() as usize,
    );
    let fits = n_min.max(1) <= n_max;
    if fits || sector.width_mm() / (2.0 * r_mid) <= MAX_FAN_DEVIATION {
        let n = if fits {
            n_nominal.clamp(n_min.max(1), n_max)
        } else {
            n_nominal
        };
        let dt = theta0 / n as f64;
        return (0..n)
            .map(|i| RadialLine {
                theta_rad: t_min + (i as f64 + 0.5) * dt,
                r_start_mm: r_in,
            })
            .collect();
    }
    let n0 = ((theta0 * r_in / s).round() as usize).min(n_max).max(2);
    let mut angles: Vec<f64> = (0..n0)
        .map(|i| t_min + (i as f64 + 0.5) * theta0 / n0 as f64)
        .collect();
    let mut lines: Vec<RadialLine> = angles
        .iter()
        .map(|&t| RadialLine {
            theta_rad: t,
            r_start_mm: r_in,
        })
        .collect();
    let mut k = 1usize;
    'generations: loop {
        // Gaps between neighbouring lines (cyclic for a ring), as (left angle, width).
        let mut gaps: Vec<(f64, f64)> = angles.windows(2).map(|w| (w[0], w[1] - w[0])).collect();
        if sector.closed {
            let (first, last) = (angles[0], angles[angles.len() - 1]);
            gaps.push((last, first + theta0 - last));
        }
        for g in spread_order(gaps.len()) {
            let (left, width) = gaps[g];
            // Where the mean pitch reaches s, but not before the halves are wide enough.
            let r_k = (s * (n0 as f64 + k as f64 - 0.5) / theta0).max(2.0 * lo / width);
            // Lines shorter than two pitches add nothing a neighbour's bead does not cover.
            if r_k > r_out - 2.0 * s {
                break 'generations;
            }
            let mut t = left + 0.5 * width;
            if t > t_min + theta0 {
                t -= theta0;
            }
            lines.push(RadialLine {
                theta_rad: t,
                r_start_mm: r_k,
            });
            angles.push(t);
            k += 1;
        }
        angles.sort_by(f64::total_cmp);
    }
    lines.sort_by(|a, b| a.theta_rad.total_cmp(&b.theta_rad));
    lines
}

/// The annulus the active lines' centre lines span: the ribbon less `inset_mm` plus half a
/// bead at each edge, so that each bead's rounded end stops `inset_mm` inside the ribbon's
/// edge, over the passive layer (whose edge rows end on the ribbon's edge). A ribbon too
/// narrow for that keeps the middle half of its width.
pub fn active_sector(sector: &Sector, inset_mm: f64, bead_width_mm: f64) -> Sector {
    let e = (inset_mm + 0.5 * bead_width_mm).min(0.25 * sector.width_mm());
    Sector {
        r_in_mm: sector.r_in_mm + e,
        r_out_mm: sector.r_out_mm - e,
        ..*sector
    }
}

/// Angular cell of each line crossing radius `r` (the lines whose bead has started there),
/// as (index into `lines`, cell angle): half the angle to each neighbour, and on an open
/// sector the whole angle to its end beyond the first and last line. The cells tile the arc,
/// so beads `r x cell` wide lay exactly the arc's area (Slic3r's flow model).
fn cells_at(sector: &Sector, lines: &[RadialLine], r: f64) -> Vec<(usize, f64)> {
    let on: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].r_start_mm <= r)
        .collect();
    let t = |k: usize| lines[on[k]].theta_rad;
    let n = on.len();
    let theta0 = sector.opening_rad;
    (0..n)
        .map(|k| {
            let left = if k > 0 {
                0.5 * (t(k) - t(k - 1))
            } else if sector.closed {
                0.5 * (t(0) + theta0 - t(n - 1))
            } else {
                t(0) - sector.start_rad
            };
            let right = if k + 1 < n {
                0.5 * (t(k + 1) - t(k))
            } else if sector.closed {
                0.5 * (t(0) + theta0 - t(n - 1))
            } else {
                sector.start_rad + theta0 - t(k)
            };
            (on[k], left + right)
        })
        .collect()
}

/// Each line as a bead from its start to the outer edge, cut into segments whose spacing is
/// the local cell width r x cell (the active layer is uniform across the width, as eq. abbb's
/// radial reference curvature needs), so the layer lays area x h in every radial band. A
/// segment ends where the line's cell changes (a neighbour starts) or after
/// `MAX_SEGMENT_RELATIVE` r (at least `s`), whichever comes first.
pub(crate) fn line_strokes(sector: &Sector, lines: &[RadialLine], s: f64) -> Vec<Stroke> {
    let mut starts: Vec<f64> = lines.iter().map(|l| l.r_start_mm).collect();
    starts.push(sector.r_out_mm);
    starts.sort_by(f64::total_cmp);
    starts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut strokes: Vec<Stroke> = lines
        .iter()
        .map(|l| Stroke {
            points: vec![Point::polar(l.r_start_mm, l.theta_rad)],
            spacings_mm: Vec::new(),
        })
        .collect();
    // Per line, the open segment: where it began and its cell angle.
    let mut open: Vec<Option<(f64, f64)>> = vec![None; lines.len()];
    let close = |st: &mut Stroke, l: &RadialLine, (a, cell): (f64, f64), b: f64| {
        st.points.push(Point::polar(b, l.theta_rad));
        st.spacings_mm.push(0.5 * (a + b) * cell);
    };
    for w in starts.windows(2) {
        let (a, b) = (w[0], w[1]);
        for (i, cell) in cells_at(sector, lines, 0.5 * (a + b)) {
            let (l, st) = (&lines[i], &mut strokes[i]);
            let mut seg = match open[i] {
                Some((r0, c)) if (c - cell).abs() <= 1e-12 * cell => (r0, c),
                Some(prev) => {
                    close(st, l, prev, a);
                    (a, cell)
                }
                None => (a, cell),
            };
            // Split [seg.0, b] into equal pieces no longer than the limit at their start.
            let limit = (MAX_SEGMENT_RELATIVE * seg.0).max(s);
            let k = ((b - seg.0) / limit).floor() as usize;
            if k >= 1 {
                let step = (b - seg.0) / (k as f64 + 1.0);
                for _ in 0..k {
                    let end = seg.0 + step;
                    close(st, l, seg, end);
                    seg = (end, cell);
                }
            }
            open[i] = Some(seg);
        }
    }
    for (i, seg) in open.iter().enumerate() {
        if let Some(seg) = *seg {
            close(&mut strokes[i], &lines[i], seg, sector.r_out_mm);
        }
    }
    strokes
}

/// One active layer over `sector` (already inset, [`active_sector`]): every line once,
/// consecutive lines in alternating direction. The layer starts at whichever end of the fan
/// is nearer `start_near` (where the nozzle is).
pub(crate) fn active_layer(
    sector: &Sector,
    s: f64,
    range: (f64, f64),
    height_mm: f64,
    z_mm: f64,
    start_near: Point,
) -> Layer {
    let lines = radial_lines(sector, s, range);
    let mut beads = line_strokes(sector, &lines, s);
    let near = |b: &Stroke| {
        b.first()
            .dist_mm(&start_near)
            .min(b.last().dist_mm(&start_near))
    };
    if let (Some(f), Some(l)) = (beads.first(), beads.last()) {
        if near(l) < near(f) {
            beads.reverse();
        }
    }
    let mut pen = start_near;
    let strokes = beads
        .into_iter()
        .map(|b| {
            let b = if b.first().dist_mm(&pen) <= b.last().dist_mm(&pen) {
                b
            } else {
                b.reversed()
            };
            pen = b.last();
            b
        })
        .collect();
    Layer {
        z_mm,
        height_mm,
        role: Role::Active,
        strokes,
    }
}
