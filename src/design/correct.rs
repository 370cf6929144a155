//! The corrections: forward solves of the written spec, and a secant step per target
//! quantity on the solver's own measurements. Each quantity is dominated by one variable
//! (the midline radius by R, the arc by theta0, the tube radius by kappa, the circumradius by
//! R at fixed R/w), so the Jacobian is taken as diagonal and each variable is scaled by
//! target / achieved: Newton's step when the quantity is proportional to its variable, as
//! eq. lambda makes them at fixed kappa w. The side count, a step function of R/w, is
//! [`super::polygon`]'s; the ring for a count and what it is scored on live here.

use super::feasible::{self, Prefer, Stack};
use super::guess::{self, Params, FACETED_MARGIN, POLYGON_KAPPA_W, TORUS_KAPPA_W};
use super::polygon::CIRCUM_TOLERANCE;
use super::target::Shape;
use super::{Design, Designer, Fab};
use crate::error::{Error, Result};
use crate::predict::Prediction;
use crate::spec::Spec;
use serde_json::{Map, Value};

/// Forward solves a torus may take, and how close each quantity is brought (half of what
/// the design promises: 1% on the midline radius and the arc, 5% on the tube radius).
const TORUS_SOLVES: usize = 4;
const TORUS_TOLERANCE: f64 = 0.005;
const TUBE_TOLERANCE: f64 = 0.025;

/// kappa w values tried for a polygon, from `POLYGON_KAPPA_W[0]` up.
const KAPPA_W_STEPS: usize = 16;

/// One ribbon solved forward: how far it is from the target (the worst quantity over its
/// tolerance), and everything the design reports about it.
pub(crate) struct Evaluated {
    pub(crate) score: f64,
    pub(crate) text: String,
    pub(crate) spec: Spec,
    pub(crate) prediction: Prediction,
    pub(crate) error: Map<String, Value>,
    pub(crate) params: Params,
    pub(crate) stack: Option<Stack>,
}

fn rel(achieved: f64, target: f64) -> f64 {
    (achieved - target) / target
}

fn measured(p: &Prediction, what: &str, v: Option<f64>) -> Result<f64> {
    v.ok_or_else(|| {
        Error::Solver(format!(
            "the forward prediction has no {what} (regime {}, facets {:?}); the target cannot be checked",
            p.record.regime, p.record.facets
        ))
    })
}

impl Designer<'_> {
    /// The route's stack (print) and thickness for `kappa`.
    fn route_for(&self, kappa: f64, prefer: Prefer) -> Result<(Option<Stack>, f64)> {
        match &self.fab {
            Fab::Print(r) => {
                let s = r.stack_for(kappa, &self.target.limits, prefer)?;
                Ok((Some(s), s.thickness_mm))
            }
            Fab::Cut { thickness_mm } => {
                if let Some([lo, hi]) = self.target.limits.thickness_mm {
                    if *thickness_mm < lo || *thickness_mm > hi {
                        return Err(Error::Infeasible {
                            limit: "limits.thickness_mm".into(),
                            why: format!(
                                "the cut's sheets make a {thickness_mm} mm bilayer, outside {lo}..{hi} mm"
                            ),
                            nearest: format!(
                                "thickness_mm = [{lo}, {}] or thinner sheets ([cut] active_thickness_mm, passive_thickness_mm)",
                                hi.max(*thickness_mm)
                            ),
                        });
                    }
                }
                Ok((None, *thickness_mm))
            }
        }
    }

    pub(crate) fn finish(&self, e: Evaluated, iterations: usize) -> Design {
        Design {
            target: self.target.clone(),
            params: e.params,
            stack: e.stack,
            spec_text: e.text,
            spec: e.spec,
            prediction: e.prediction,
            error: e.error,
            iterations,
            forward_solves: self.solves,
            rounds: Vec::new(),
            pre_stretch: None,
            wall_s: 0.0,
        }
    }
}

/// Design a torus segment (or a closed toroidal ring).
pub fn torus(d: &mut Designer) -> Result<Design> {
    let Shape::Torus {
        midline_radius_mm: rm,
        tube_radius_mm: rho,
        arc_deg,
    } = d.target.shape
    else {
        return Err(Error::Solver("torus design of a polygon target".into()));
    };
    let mut kappa = 1.0 / rho;
    let (mut stack, t) = d.route_for(kappa, Prefer::Usual)?;
    let cap = TORUS_KAPPA_W.min(kappa * feasible::max_width_mm(&d.target.limits));
    let y = guess::toroidal_kappa_w(rm, t, kappa, cap);
    let mut p = guess::torus(rm, arc_deg, kappa, y, t);
    if let (Some(o), Some(a)) = (p.opening_deg, arc_deg) {
        if o >= 360.0 {
            return Err(Error::Infeasible {
                limit: "target.arc_deg".into(),
                why: format!("{a} deg at lambda = {:.4} needs a flat arc of {o:.1} deg, more than a full ring", a / o),
                nearest: format!("arc_deg = {:.1}, or closed = true", 359.0 * a / o),
            });
        }
    }
    fits_or_nearest(d, &p, stack.as_ref(), rm)?;
    let mut best: Option<Evaluated> = None;
    let mut rounds = 0;
    for _ in 0..TORUS_SOLVES {
        rounds += 1;
        let text = d.spec_text(&p, stack.as_ref());
        let (spec, pred) = d.forward(&text)?;
        let s = &pred.record.shape;
        let m_r = measured(&pred, "midline radius", s.midline_radius_mm)?;
        let m_t = measured(&pred, "tube radius", s.tube_radius_mm)?;
        let mut err = Map::new();
        err.insert("midline_radius_mm".into(), rel(m_r, rm).into());
        err.insert("tube_radius_mm".into(), rel(m_t, rho).into());
        let mut worst = (rel(m_r, rm) / TORUS_TOLERANCE)
            .abs()
            .max((rel(m_t, rho) / TUBE_TOLERANCE).abs());
        let m_a = match arc_deg {
            Some(a) => {
                let m_a = measured(&pred, "arc", s.arc_deg)?;
                err.insert("arc_deg".into(), rel(m_a, a).into());
                worst = worst.max((rel(m_a, a) / TORUS_TOLERANCE).abs());
                Some(m_a)
            }
            None => None,
        };
        let improved = best.as_ref().is_none_or(|b| worst < b.score);
        let (old_p, old_stack) = (p, stack);
        if improved {
            best = Some(Evaluated {
                score: worst,
                text,
                spec,
                prediction: pred,
                error: err,
                params: old_p,
                stack: old_stack,
            });
        }
        if worst <= 1.0 {
            break;
        }
        p.mid_radius_mm *= rm / m_r;
        if let (Some(o), Some(a), Some(m_a)) = (p.opening_deg, arc_deg, m_a) {
            p.opening_deg = Some((o * a / m_a).min(359.9));
        }
        kappa *= m_t / rho;
        p.kappa_per_mm = kappa;
        stack = d.route_for(kappa, Prefer::Usual)?.0;
    }
    let b = best.ok_or_else(|| Error::Solver("no forward solve ran".into()))?;
    Ok(d.finish(b, rounds))
}

/// The spec of `p` must be one the route can make; a footprint too big for the bed becomes
/// the nearest midline radius that fits (bisection on R at fixed w).
fn fits_or_nearest(d: &Designer, p: &Params, stack: Option<&Stack>, rm: f64) -> Result<()> {
    let text = d.spec_text(p, stack);
    let e = match d.spec(&text) {
        Ok(_) => return Ok(()),
        Err(e) => e,
    };
    let key_is_radius = matches!(&e, Error::Invalid { key, .. } if key == "ribbon.mid_radius_mm");
    if !key_is_radius {
        return Err(e);
    }
    let fits = |s: f64| {
        let q = Params {
            mid_radius_mm: p.mid_radius_mm * s,
            ..*p
        };
        d.spec(&d.spec_text(&q, stack)).is_ok()
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Err(Error::Infeasible {
        limit: format!(
            "the {} route's bed or sheet",
            feasible::route_key(d.target.make)
        ),
        why: format!(
            "a midline radius of {rm} mm needs R = {:.1} mm, w = {:.1} mm: {e}",
            p.mid_radius_mm, p.width_mm
        ),
        nearest: format!("midline_radius_mm = {:.1}", rm * lo),
    })
}

/// How far a prediction is from a polygon target: the circumradius error over
/// [`CIRCUM_TOLERANCE`] when the lowest state has n sides (infinite otherwise), and the error
/// per target quantity.
pub(crate) fn measured_polygon(p: &Prediction, n: u32, rc: f64) -> (f64, Map<String, Value>) {
    let facets = p.record.facets;
    let c = p.record.shape.circumradius_mm;
    let mut err = Map::new();
    err.insert(
        "sides".into(),
        facets.map_or(Value::Null, |m| (m as i64 - n as i64).into()),
    );
    err.insert(
        "circumradius_mm".into(),
        c.map_or(Value::Null, |c| rel(c, rc).into()),
    );
    let score = match (facets == Some(n as usize), c) {
        (true, Some(c)) => (rel(c, rc) / CIRCUM_TOLERANCE).abs(),
        _ => f64::INFINITY,
    };
    (score, err)
}

/// The ring for `sides` (eq. theta, possibly fractional) at mid-radius `r`: width from R/w,
/// kappa w the smallest in `POLYGON_KAPPA_W` that puts it `FACETED_MARGIN` below the faceted
/// boundary at the route's thinnest stack. Refused, naming the binding limit, when the width,
/// the bed or the thickness cannot allow it.
pub fn ring(d: &Designer, n: u32, rc: f64, sides: f64, r: f64) -> Result<(Params, Option<Stack>)> {
    let rw = guess::r_over_w(sides);
    let w = fits(d, n, rc, rw, r)?;
    let to_rc = rc / r;
    let mut thinnest: Option<(f64, f64)> = None;
    let mut last_err = None;
    for k in 0..=KAPPA_W_STEPS {
        let y = POLYGON_KAPPA_W[0]
            + (POLYGON_KAPPA_W[1] - POLYGON_KAPPA_W[0]) * k as f64 / KAPPA_W_STEPS as f64;
        let kappa = y / w;
        let (stack, t) = match d.route_for(kappa, Prefer::Thin) {
            Ok(s) => s,
            Err(e) => {
                last_err = Some(e);
                continue;
            }
        };
        let ratio = guess::boundary_ratio(r, w, t, y);
        if thinnest.is_none_or(|(tt, _)| t < tt) {
            thinnest = Some((t, y));
        }
        if ratio * FACETED_MARGIN > 1.0 {
            continue;
        }
        let p = Params {
            mid_radius_mm: r,
            width_mm: w,
            opening_deg: None,
            kappa_per_mm: kappa,
        };
        match d.spec(&d.spec_text(&p, stack.as_ref())) {
            Ok(_) => return Ok((p, stack)),
            Err(e) => last_err = Some(e),
        }
    }
    let Some((t, _)) = thinnest else {
        return Err(last_err.unwrap_or(Error::Solver("no kappa w was tried".into())));
    };
    let y = POLYGON_KAPPA_W[1];
    let t_max = t / (FACETED_MARGIN * guess::boundary_ratio(r, w, t, y));
    let r_need = guess::faceted_min_radius_mm(rw, t, y);
    let nearest = match &d.fab {
        Fab::Print(pr) if r_need > pr.max_mid_radius_mm(rw) => format!(
            "none with {n} sides on this bed at t = {t:.3} mm (it needs circumradius {:.0} mm); fewer sides, or a thinner bilayer",
            to_rc * r_need
        ),
        _ => format!("circumradius_mm = {:.1} (at t = {t:.3} mm)", to_rc * r_need),
    };
    Err(Error::Infeasible {
        limit: match d.fab {
            Fab::Print(_) if d.target.limits.thickness_mm.is_some() => "limits.thickness_mm".into(),
            Fab::Print(_) => "the print's thinnest layers".into(),
            Fab::Cut { .. } => "the cut's sheet thickness".into(),
        },
        why: format!(
            "a {n}-sided ring of circumradius {rc} mm (R = {r:.1} mm, w = {w:.2} mm) facets only below R t kappa^2 = X_b / {FACETED_MARGIN} (eq. trans1/trans2, calibrated), i.e. t <= {t_max:.3} mm even at kappa w = 2 pi, and the thinnest bilayer the route makes there is {t:.3} mm"
        ),
        nearest,
    })
}

/// The width of a ring of R/w = `rw` at mid-radius `r`, refused, naming the binding limit
/// and the nearest circumradius, when the width limit or the printer's bed cannot take it.
fn fits(d: &Designer, n: u32, rc: f64, rw: f64, r: f64) -> Result<f64> {
    let w = r / rw;
    let to_rc = rc / r;
    let max_w = feasible::max_width_mm(&d.target.limits);
    if w > max_w {
        return Err(Error::Infeasible {
            limit: "limits.max_width_mm".into(),
            why: format!(
                "a {n}-sided ring needs R/w = {rw:.2} (eq. theta); circumradius {rc} mm is R = {r:.1} mm, so w = {w:.1} mm > {max_w} mm"
            ),
            nearest: format!("circumradius_mm = {:.1}", to_rc * rw * max_w),
        });
    }
    if let Fab::Print(pr) = &d.fab {
        let r_max = pr.max_mid_radius_mm(rw);
        if r > r_max {
            return Err(Error::Infeasible {
                limit: format!("the {}'s bed", pr.printer_name),
                why: format!(
                    "a {n}-sided ring needs R/w = {rw:.2} (eq. theta); circumradius {rc} mm is R = {r:.1} mm, w = {w:.1} mm, {:.0} mm across, and the bed is {} x {} mm",
                    2.0 * r + w,
                    pr.bed_mm[0],
                    pr.bed_mm[1]
                ),
                nearest: format!("circumradius_mm = {:.1}", to_rc * r_max),
            });
        }
    }
    Ok(w)
}

/// The ring for `sides` (eq. theta, possibly fractional) at mid-radius `r` with kappa w and
/// the bilayer held at `held`'s (a polygon's search after its first round): w from R/w,
/// kappa = kappa w / w, the print's active strain re-solved on the same layers (or the
/// nearest thickness that reaches kappa). Holding them keeps the ring on one line of the
/// phase diagram, where the count rises with R/w (eq. theta). Refused, naming the binding
/// limit, when the width, the bed or the strain cannot allow it.
pub fn ring_held(
    d: &Designer,
    n: u32,
    rc: f64,
    sides: f64,
    r: f64,
    held: (&Params, Option<&Stack>),
) -> Result<(Params, Option<Stack>)> {
    let rw = guess::r_over_w(sides);
    let w = fits(d, n, rc, rw, r)?;
    let (p0, stack0) = held;
    let kappa = p0.kappa_per_mm * p0.width_mm / w;
    let stack = match (&d.fab, stack0) {
        (Fab::Print(pr), Some(s)) => Some(pr.stack_near(s, kappa, &d.target.limits)?),
        _ => None,
    };
    let p = Params {
        mid_radius_mm: r,
        width_mm: w,
        opening_deg: None,
        kappa_per_mm: kappa,
    };
    d.spec(&d.spec_text(&p, stack.as_ref()))?;
    Ok((p, stack))
}
