//! Polygon designs: a closed ring whose lowest-energy state is the asked regular polygon.
//!
//! Every round is one full prediction of the spec about to be written, at its own mesh:
//! what `ribbonfab predict` runs on it (the flat start and the polygon seeds around eq.
//! theta's count). The states of a thin ring lie within a few percent of each other in
//! energy, and a coarser mesh, whose corners cost more, ranks them differently, so the side
//! count is settled on the prediction that is checked. eq. theta maps a (fractional) count to
//! R/w; the solver's lowest state has m sides where n were asked, and eq. theta's count is
//! scaled by n / m, the solver's count over eq. theta's measured on this ribbon. Once the
//! count is right, R is scaled by circumradius target / achieved (the shape scales with R at
//! fixed R/w).

use super::correct::{measured_polygon, Evaluated};
use super::target::Shape;
use super::{Design, Designer};
use crate::error::{Error, Result};
use crate::predict::Prediction;

/// Forward predictions a polygon may take.
const POLYGON_SOLVES: usize = 4;

/// The circumradius error the design promises.
const PROMISE: f64 = 0.03;

/// The fewest sides, as a fraction of n, the first round may ask eq. theta for.
const FIRST_FLOOR: f64 = 1.5;

/// The largest factor one round moves eq. theta's count by.
const MAX_STEP: f64 = 1.3;

/// The circumradius tolerance: half the 3% the design promises.
pub(crate) const CIRCUM_TOLERANCE: f64 = 0.015;

/// Where a polygon round leaves the two design variables, eq. theta's (fractional) count
/// and the mid-radius, and the counts tried so far that gave too many and too few sides.
#[derive(Debug, Clone, Copy)]
struct Ring {
    sides: f64,
    mid_radius_mm: f64,
    too_many: Option<f64>,
    too_few: Option<f64>,
}

impl Ring {
    /// Move toward the target on what a prediction found: R by circumradius target /
    /// achieved when the lowest state is the asked polygon; else eq. theta's count, by the
    /// geometric mean of the closest counts that gave too many and too few sides once both
    /// are known (the count a ring takes is a step function of R/w, so a ratio step can
    /// jump over it), and before that by n / m for the m sides the solver's lowest state has
    /// (the solver's count over eq. theta's, measured on this ribbon; an unfaceted ring is
    /// too wide for any).
    fn correct(&mut self, p: &Prediction, n: u32, rc: f64) {
        let m = p.record.facets.unwrap_or(0);
        if m == n as usize {
            if let Some(c) = p.record.shape.circumradius_mm {
                self.mid_radius_mm *= rc / c;
            }
            return;
        }
        let s = self.sides;
        if m > n as usize {
            self.too_many = Some(self.too_many.map_or(s, |a| a.min(s)));
        } else {
            self.too_few = Some(self.too_few.map_or(s, |b| b.max(s)));
        }
        self.sides = match (self.too_many, self.too_few) {
            (Some(a), Some(b)) => (a * b).sqrt(),
            _ if m == 0 => s * MAX_STEP,
            _ => s * (n as f64 / m as f64).clamp(1.0 / MAX_STEP, MAX_STEP),
        }
        .max(2.5);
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
    let mut rounds = 0;
    // Each round's lowest state: its sides, circumradius and the ring (R, w) it came from.
    let mut found: Vec<(Option<usize>, Option<f64>, f64, f64)> = Vec::new();
    for _ in 0..POLYGON_SOLVES {
        rounds += 1;
        let (p, stack) = super::correct::ring(d, n, rc, ring.sides, ring.mid_radius_mm)?;
        let text = d.spec_text(&p, stack.as_ref());
        let (spec, pred) = d.forward(&text)?;
        found.push((
            pred.record.facets,
            pred.record.shape.circumradius_mm,
            p.mid_radius_mm,
            p.width_mm,
        ));
        let (score, error) = measured_polygon(&pred, n, rc);
        let done = score <= 1.0;
        ring.correct(&pred, n, rc);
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
        if done {
            break;
        }
    }
    match best {
        Some(b) if b.score <= PROMISE / CIRCUM_TOLERANCE => Ok(d.finish(b, rounds)),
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
/// found (the count a ring takes is not monotone in R/w once kappa w and the stack follow
/// it, and on a uniform mesh more corners look cheaper), and as the nearest feasible target
/// the found count closest to n, at the circumradius its ring reached.
fn never_n(
    n: u32,
    rc: f64,
    rounds: usize,
    found: &[(Option<usize>, Option<f64>, f64, f64)],
) -> Error {
    let seen: Vec<String> = found
        .iter()
        .map(|(m, _, r, w)| {
            format!(
                "{} at R/w = {:.2}",
                m.map_or("unfaceted".to_string(), |m| format!("{m} sides")),
                r / w
            )
        })
        .collect();
    let nearest = found
        .iter()
        .filter_map(|&(m, c, r, w)| Some((m?, c?, r, w)))
        .min_by_key(|&(m, ..)| ((m as i64 - n as i64).abs(), m))
        .map_or(
            "fewer sides, or a larger circumradius_mm".to_string(),
            |(m, c, r, w)| {
                format!(
                    "sides = {m} (its ring R = {r:.1} mm, w = {w:.2} mm reached circumradius {c:.1} mm)"
                )
            },
        );
    Error::Infeasible {
        limit: "target.sides".into(),
        why: format!(
            "in {rounds} forward solves the lowest-energy state found never had {n} sides ({}); circumradius {rc} mm",
            seen.join(", ")
        ),
        nearest,
    }
}

/// eq. theta's count for the first round: n itself when the route can make that ring, else
/// the largest count down to n / `FIRST_FLOOR` it can make (a wider ring facets at a
/// thicker bilayer, and the solver's preferred count, measured on that first round, may
/// well need it). Refused, naming the binding limit, when even the floor cannot be made.
fn first_sides(d: &Designer, n: u32, rc: f64) -> Result<f64> {
    let makes = |s: f64| super::correct::ring(d, n, rc, s, rc).map(|_| ());
    let top = n as f64;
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
    fn a_count_never_found_is_refused_naming_the_closest_count_found() {
        let found = [
            (Some(10), Some(58.0), 60.0, 11.8),
            (Some(8), Some(61.0), 60.0, 11.6),
            (Some(6), Some(59.0), 60.0, 13.6),
            (None, None, 60.0, 16.0),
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
        assert!(why.contains("unfaceted at R/w = 3.75"), "{why}");
        // 6 and 8 are both one off; the fewer sides are named.
        assert!(
            nearest.starts_with("sides = 6 ") && nearest.contains("59.0 mm"),
            "{nearest}"
        );
        let e = never_n(7, 60.0, 1, &found[3..]);
        assert!(e.to_string().contains("fewer sides"), "{e}");
    }
}
