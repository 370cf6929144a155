//! Polygon designs: a closed ring whose lowest-energy state is the asked regular polygon.
//!
//! Every round is one full prediction of the spec about to be written, at its own mesh:
//! what `ribbonfab predict` runs on it (the flat start and the polygon seeds around eq.
//! theta's count). The states of a thin ring lie within a few percent of each other in
//! energy, and a coarser mesh, whose corners cost more, ranks them differently, so the side
//! count is settled on the prediction that is checked. The first round chooses kappa w and
//! the bilayer (eq. trans1/trans2: far enough inside the faceted regime); later rounds hold
//! them and move R/w alone, along which eq. theta's count n ~ 2 pi / theta_c rises, and so
//! does the solver's. eq. theta maps a (fractional) count to R/w; the solver's lowest state
//! has m sides where n were asked, and the count is scaled by n / m until too few and too
//! many sides are both found, then interpolated between them on the sides found. Once the
//! count is right, R is scaled by circumradius target / achieved (the shape scales with R at
//! fixed R/w).

use super::correct::{measured_polygon, Evaluated};
use super::feasible::Stack;
use super::guess::Params;
use super::target::Shape;
use super::{Design, Designer};
use crate::error::{Error, Result};

/// Forward predictions a polygon may take.
const POLYGON_SOLVES: usize = 5;

/// The circumradius error the design promises.
const PROMISE: f64 = 0.03;

/// The solver's count over eq. theta's on the designed rings (the thin rings' lowest state
/// has more sides than eq. theta's rounded count): the first round asks eq. theta for
/// n / this, so it starts near the R/w it ends at, and the kappa w and bilayer it chooses
/// and holds suit the rings the search then solves (docs/design.md has the ratios the
/// square to octagon designs ended at).
const SOLVER_OVER_THETA: f64 = 1.35;

/// The fewest sides, as a fraction of the first count, the first round may ask eq. theta for.
const FIRST_FLOOR: f64 = 1.3;

/// The largest factor one round moves eq. theta's count by before the count is bracketed.
const MAX_STEP: f64 = 1.3;

/// A bracket narrower than this (relative, in eq. theta's count) with n - 1 sides below and
/// n + 1 above has no n-gon between: the count steps over n.
const BRACKET_CLOSED: f64 = 0.02;

/// The circumradius tolerance: half the 3% the design promises.
pub(crate) const CIRCUM_TOLERANCE: f64 = 0.015;

/// What one round's prediction found: the lowest state's sides and circumradius, the ring
/// (R, w, kappa w, t) it came from, and how long the prediction took.
#[derive(Debug, Clone, Copy, serde::Serialize)]
struct Round {
    facets: Option<usize>,
    circumradius_mm: Option<f64>,
    mid_radius_mm: f64,
    width_mm: f64,
    kappa_w: f64,
    thickness_mm: f64,
    wall_s: f64,
}

/// Where a polygon round leaves the two design variables, eq. theta's (fractional) count
/// and the mid-radius, and the closest counts tried so far that gave too many and too few
/// sides, with the sides they gave.
#[derive(Debug, Clone, Copy)]
struct Ring {
    sides: f64,
    mid_radius_mm: f64,
    too_many: Option<(f64, usize)>,
    too_few: Option<(f64, usize)>,
}

impl Ring {
    /// Move toward the target on what a prediction found: R by circumradius target /
    /// achieved when the lowest state is the asked polygon. Else eq. theta's count: with
    /// kappa w and t held the solver's count rises with R/w, so once one round gave too few
    /// sides and another too many, the count is interpolated between them on the sides they
    /// gave (kept off both ends, so the bracket shrinks); before that it is scaled by n / m
    /// for the m sides found (the solver's count over eq. theta's, measured on this ribbon;
    /// an unfaceted ring is too wide for any).
    fn correct(&mut self, m: Option<usize>, c: Option<f64>, n: u32, rc: f64) {
        let m = m.unwrap_or(0);
        if m == n as usize {
            if let Some(c) = c {
                self.mid_radius_mm *= rc / c;
            }
            return;
        }
        let s = self.sides;
        if m > n as usize {
            if self.too_many.is_none_or(|(a, _)| s < a) {
                self.too_many = Some((s, m));
            }
        } else if self.too_few.is_none_or(|(b, _)| s > b) {
            self.too_few = Some((s, m));
        }
        self.sides = match (self.too_few, self.too_many) {
            (Some((b, mb)), Some((a, ma))) if mb > 0 => {
                let f = (n as f64 - mb as f64) / (ma as f64 - mb as f64);
                b + (a - b) * f.clamp(0.2, 0.8)
            }
            (Some((b, _)), Some((a, _))) => (a * b).sqrt(),
            _ if m == 0 => s * MAX_STEP,
            _ => s * (n as f64 / m as f64).clamp(1.0 / MAX_STEP, MAX_STEP),
        }
        .max(2.5);
    }

    /// The count steps over n: n - 1 sides (or fewer) and n + 1 (or more) within
    /// `BRACKET_CLOSED` of each other in eq. theta's count.
    fn closed(&self) -> bool {
        matches!((self.too_few, self.too_many), (Some((b, _)), Some((a, _))) if a / b - 1.0 < BRACKET_CLOSED)
    }
}

/// Design a closed ring that folds into a regular polygon.
pub fn polygon(d: &mut Designer) -> Result<Design> {
    let Shape::Polygon {
        sides: n,
        circumradius_mm: rc,
    } = d.target.shape
    else {
        return Err(Error::Solver("polygon design of a torus target".into()));
    };
    // The corners sit near the reference midline circle, so R starts at the circumradius.
    let mut ring = Ring {
        sides: first_sides(d, n, rc)?,
        mid_radius_mm: rc,
        too_many: None,
        too_few: None,
    };
    let mut best: Option<Evaluated> = None;
    let mut held: Option<(Params, Option<Stack>)> = None;
    let mut rounds = 0;
    let mut found: Vec<Round> = Vec::new();
    for _ in 0..POLYGON_SOLVES {
        rounds += 1;
        let (p, stack) = match &held {
            None => super::correct::ring(d, n, rc, ring.sides, ring.mid_radius_mm)?,
            Some((p0, s0)) => super::correct::ring_held(
                d,
                n,
                rc,
                ring.sides,
                ring.mid_radius_mm,
                (p0, s0.as_ref()),
            )?,
        };
        // The next round holds this one's kappa w and bilayer (the same as the first's
        // unless its layers ran out of strain range here).
        held = Some((p, stack));
        let text = d.spec_text(&p, stack.as_ref());
        let (spec, pred) = d.forward(&text)?;
        let r = Round {
            facets: pred.record.facets,
            circumradius_mm: pred.record.shape.circumradius_mm,
            mid_radius_mm: p.mid_radius_mm,
            width_mm: p.width_mm,
            kappa_w: p.kappa_per_mm * p.width_mm,
            thickness_mm: pred.record.thickness_mm,
            wall_s: pred.record.wall_s,
        };
        found.push(r);
        let (score, error) = measured_polygon(&pred, n, rc);
        let done = score <= 1.0;
        ring.correct(r.facets, r.circumradius_mm, n, rc);
        if score.is_finite() && best.as_ref().is_none_or(|b| score < b.score) {
            best = Some(Evaluated {
                score,
                text,
                spec,
                prediction: pred,
                error,
                params: p,
                stack,
            });
        }
        if done || (best.is_none() && ring.closed()) {
            break;
        }
    }
    match best {
        Some(b) if b.score <= PROMISE / CIRCUM_TOLERANCE => {
            let mut design = d.finish(b, rounds);
            design.rounds = found
                .iter()
                .map(|f| serde_json::to_value(f).unwrap_or_default())
                .collect();
            Ok(design)
        }
        Some(b) => Err(Error::Solver(format!(
            "after {rounds} forward solves the best ring (R = {:.1} mm, w = {:.2} mm) has {n} sides but its circumradius is {:.1}% off the target",
            b.params.mid_radius_mm,
            b.params.width_mm,
            100.0 * b.score * CIRCUM_TOLERANCE
        ))),
        None => Err(never_n(n, rc, rounds, &found)),
    }
}

/// The refusal of a target whose count no round's lowest state had: the counts the rounds
/// found against R/w at the kappa w and t they held, and as the nearest feasible target the
/// found count closest to n, at the circumradius its ring reached.
fn never_n(n: u32, rc: f64, rounds: usize, found: &[Round]) -> Error {
    let seen: Vec<String> = found
        .iter()
        .map(|f| {
            format!(
                "{} at R/w = {:.2}{}",
                f.facets
                    .map_or("unfaceted".to_string(), |m| format!("{m} sides")),
                f.mid_radius_mm / f.width_mm,
                match found.first() {
                    Some(g) if (g.thickness_mm - f.thickness_mm).abs() > 1e-9 => {
                        format!(" (t = {:.3} mm)", f.thickness_mm)
                    }
                    _ => String::new(),
                }
            )
        })
        .collect();
    let held = found.first().map_or(String::new(), |f| {
        format!(
            " (kappa w = {:.2} held; t = {:.3} mm where not given)",
            f.kappa_w, f.thickness_mm
        )
    });
    let nearest = found
        .iter()
        .filter_map(|f| Some((f.facets?, f.circumradius_mm?, f)))
        .min_by_key(|&(m, ..)| ((m as i64 - n as i64).abs(), m))
        .map_or(
            "fewer sides, or a larger circumradius_mm".to_string(),
            |(m, c, f)| {
                format!(
                    "sides = {m} (its ring R = {:.1} mm, w = {:.2} mm reached circumradius {c:.1} mm)",
                    f.mid_radius_mm, f.width_mm
                )
            },
        );
    Error::Infeasible {
        limit: "target.sides".into(),
        why: format!(
            "in {rounds} forward solves the lowest-energy state found never had {n} sides ({}{held}); circumradius {rc} mm",
            seen.join(", ")
        ),
        nearest,
    }
}

/// eq. theta's count for the first round: n itself when the route can make that ring, else
/// the largest count down to that over `FIRST_FLOOR` it can make (a wider ring facets at a
/// thicker bilayer, and the solver's preferred count, measured on that first round, may
/// well need it). Refused, naming the binding limit, when even the floor cannot be made.
fn first_sides(d: &Designer, n: u32, rc: f64) -> Result<f64> {
    let makes = |s: f64| super::correct::ring(d, n, rc, s, rc).map(|_| ());
    let top = n as f64 / SOLVER_OVER_THETA;
    if makes(top).is_ok() {
        return Ok(top);
    }
    let mut lo = top / FIRST_FLOOR;
    makes(lo)?;
    let mut hi = top;
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if makes(mid).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

#[cfg(test)]
mod test {
    use super::*;

    #[test]
    fn the_count_is_bracketed_then_interpolated_on_the_sides_found() {
        let mut ring = Ring {
            sides: 8.0,
            mid_radius_mm: 80.0,
            too_many: None,
            too_few: None,
        };
        // 12 sides where 8 were asked: at most a factor MAX_STEP down.
        ring.correct(Some(12), Some(78.0), 8, 80.0);
        assert!((ring.sides - 8.0 / MAX_STEP).abs() < 1e-12);
        // 7 sides at that count: 8 lies a fifth of the way from 7 to 12.
        let low = ring.sides;
        ring.correct(Some(7), Some(75.0), 8, 80.0);
        assert!((ring.sides - (low + 0.2 * (8.0 - low))).abs() < 1e-12);
        assert!(!ring.closed());
        // 9 sides just above the 7: interpolated half way, and n sides then scale R only.
        let high = ring.sides;
        ring.correct(Some(9), Some(81.0), 8, 80.0);
        assert!((ring.sides - 0.5 * (low + high)).abs() < 1e-12);
        let s = ring.sides;
        ring.correct(Some(8), Some(76.0), 8, 80.0);
        assert_eq!(ring.sides, s);
        assert!((ring.mid_radius_mm - 80.0 * 80.0 / 76.0).abs() < 1e-12);
        // A bracket of 7 and 9 sides 0.5% apart in count has no 8-gon between.
        ring.too_few = Some((6.0, 7));
        ring.too_many = Some((6.03, 9));
        assert!(ring.closed());
    }

    #[test]
    fn a_count_never_found_is_refused_naming_the_closest_count_found() {
        let f = |m: Option<usize>, c: Option<f64>, r: f64, w: f64| Round {
            facets: m,
            circumradius_mm: c,
            mid_radius_mm: r,
            width_mm: w,
            kappa_w: 4.32,
            thickness_mm: 0.15,
            wall_s: 1.0,
        };
        let found = [
            f(Some(10), Some(58.0), 60.0, 11.8),
            f(Some(8), Some(61.0), 60.0, 11.6),
            f(Some(6), Some(59.0), 60.0, 13.6),
            f(None, None, 60.0, 16.0),
        ];
        let e = never_n(7, 60.0, 4, &found);
        let Error::Infeasible {
            limit,
            why,
            nearest,
        } = &e
        else {
            panic!("{e}")
        };
        assert_eq!(limit, "target.sides");
        assert!(why.contains("never had 7 sides") && why.contains("10 sides at R/w = 5.08"));
        assert!(
            why.contains(
                "unfaceted at R/w = 3.75 (kappa w = 4.32 held; t = 0.150 mm where not given)"
            ),
            "{why}"
        );
        // 6 and 8 are both one off; the fewer sides are named.
        assert!(
            nearest.starts_with("sides = 6 ") && nearest.contains("59.0 mm"),
            "{nearest}"
        );
        let e = never_n(7, 60.0, 1, &found[3..]);
        assert!(e.to_string().contains("fewer sides"), "{e}");
    }
}
