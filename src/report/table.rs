//! The prediction table: the solved ribbon beside the paper's analytic model, one (quantity,
//! value) row each, then one row per distinct converged state. `plan` puts it in
//! `report.html`; `predict` prints it.

use super::number::num;
use crate::predict::{Record, State};
use crate::spec::Ribbon;

/// "converged", or why the solve stopped.
pub(crate) fn status(r: &Record) -> &'static str {
    if r.converged {
        "converged"
    } else {
        r.stop.as_str()
    }
}

fn opt4(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.4}"))
}

/// The rows for one prediction of `ribbon`.
pub(crate) fn prediction_rows(ribbon: &Ribbon, r: &Record) -> Vec<(String, String)> {
    let a = &r.analytic;
    let k = &r.kappa;
    let row = |label: &str, value: String| (label.to_string(), value);
    vec![
        row(
            "R, w, t (mm)",
            format!(
                "{}, {}, {}",
                ribbon.mid_radius_mm,
                ribbon.width_mm,
                // A thickness summed from layer heights carries round-off: 0.45, not
                // 0.45000000000000007.
                (r.thickness_mm * 1e9).round() / 1e9
            ),
        ),
        row(
            "kappa target / used at inner, mid, outer (1/mm)",
            format!(
                "{:.4} / {:.4}, {:.4}, {:.4} ({} route, {:+.1}%)",
                k.target_per_mm,
                k.used_per_mm[0],
                k.used_per_mm[1],
                k.used_per_mm[2],
                crate::predict::record::route_name(k.route),
                100.0 * k.relative_to_target
            ),
        ),
        row(
            "kappa w, R t kappa^2",
            format!("{}, {}", num(a.kappa_w, 4), num(a.rtk2, 4)),
        ),
        row(
            "regime: solver / analytic",
            format!("{} / {}", r.regime, a.regime),
        ),
        row(
            "analytic: faceted below t / toroidal above t (mm)",
            format!(
                "{:.4} / {:.4}",
                a.faceted_below_thickness_mm, a.toroidal_above_thickness_mm
            ),
        ),
        row(
            "overcurvature lambda: solver / surface of revolution / eq. (lambda)",
            format!(
                "{} / {} / {:.4}",
                opt4(r.overcurvature),
                opt4(a.lambda_revolution),
                a.lambda
            ),
        ),
        row("facets: solver / eq. (theta) sides", facets(r)),
        row(
            "cross-section curvature (1/mm)",
            num(r.cross_section_curvature_per_mm, 4),
        ),
    ]
    .into_iter()
    .chain(shape_rows(r))
    .chain([
        row(
            "energy U: stretching / bending / total",
            format!(
                "{} / {} / {}",
                num(r.energy.stretching, 4),
                num(r.energy.bending, 4),
                num(r.energy.total, 4)
            ),
        ),
        row(
            "solve",
            format!(
                "{} triangles, {} iterations, |g|/|g0| = {:.1e}, {:.2} s, {}",
                r.triangles,
                r.iterations,
                r.gradient_norm,
                r.wall_s,
                r.stop.as_str()
            ),
        ),
        row("initial states tried", attempts(r)),
        row("converged states: lowest / paper's rule", state_choice(r)),
    ])
    .chain(state_rows(r))
    .collect()
}

/// The actuated shape in the units a design target is stated in, one row per measure the
/// kept state has (midline radius and arc of an open arc, tube radius, a faceted ring's
/// circumradius), as `predict --json` has them (`midline_radius_mm`, `arc_deg`,
/// `tube_radius_mm`, `circumradius_mm`).
fn shape_rows(r: &Record) -> Vec<(String, String)> {
    let s = &r.shape;
    [
        ("midline radius (mm)", s.midline_radius_mm),
        ("arc (deg)", s.arc_deg),
        ("tube radius (mm)", s.tube_radius_mm),
        ("circumradius (mm)", s.circumradius_mm),
    ]
    .into_iter()
    .filter_map(|(label, v)| v.map(|v| (label.to_string(), format!("{v:.3}"))))
    .collect()
}

/// One state's facets (or regime when unfaceted).
fn shape(s: &State) -> String {
    match s.facets {
        Some(n) => format!("{n} facets"),
        None => s.regime.to_string(),
    }
}

/// Which state is lowest and which the paper's rule (eq. theta) predicts.
fn state_choice(r: &Record) -> String {
    let rule = match crate::predict::states::paper_facets(&r.analytic) {
        Some(n) => format!("{n} facets (eq. theta)"),
        None => "unfaceted (not in the faceted regime)".into(),
    };
    let found = r.states.iter().position(|s| s.paper_rule);
    let where_rule = match found {
        Some(0) => ", the lowest".to_string(),
        Some(k) => {
            // Ranked on a finer mesh, the gap that ranked it.
            let gap = r.states[k].gap_over(&r.states[0]);
            format!(", state {} (+{:.2}% above the lowest)", k + 1, 100.0 * gap)
        }
        None => ", not among the converged states".into(),
    };
    let lowest = r.states.first().map_or("none converged".into(), shape);
    let seeds = crate::predict::states::polygon_seeds(&r.attempts);
    let edge = match r.states.first().and_then(|s| s.facets) {
        Some(m) if seeds.len() >= 2 && crate::predict::states::at_most_sides_tried(&seeds, m) => {
            format!(
                "; the lowest has the most sides tried (polygon seeds {}): `[solver] extra_seeds = 2` tries more (off by default, docs/solver.md)",
                seeds.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
            )
        }
        _ => String::new(),
    };
    let close = match r.states.iter().find(|s| s.within_count_spread) {
        Some(s) => format!(
            "; {} is only {:.2}% above, as close as the minima of one count lie on a mesh this coarse (about {:.0}%): its energy does not decide between the counts; a finer mesh does (docs/solver.md, \"Faceted rings\")",
            shape(s),
            100.0 * s.gap_over(&r.states[0]),
            100.0 * crate::predict::states::COUNT_SPREAD_RELATIVE
        ),
        None => String::new(),
    };
    format!(
        "{lowest} / {rule}{where_rule}; {} distinct{edge}{close}",
        r.states.len()
    )
}

/// One row per distinct converged state, lowest energy first.
fn state_rows(r: &Record) -> Vec<(String, String)> {
    r.states
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let lambda = s
                .overcurvature
                .map_or(String::new(), |l| format!(", lambda {l:.4}"));
            let stable = match s.stable {
                Some(true) => ", stable",
                Some(false) => ", saddle",
                None => "",
            };
            let starts: Vec<String> = s
                .initials
                .iter()
                .map(crate::predict::record::initial_name)
                .collect();
            let finer: String = s
                .refined
                .iter()
                .map(|l| {
                    let facets = l.facets.map_or("no".into(), |n| n.to_string());
                    let stop = if l.converged { "" } else { ", not converged" };
                    format!(
                        "; on {} triangles U = {:.4e} (+{:.2}%, {facets} facets{stop})",
                        l.triangles,
                        l.energy.total,
                        100.0 * l.relative_gap
                    )
                })
                .collect();
            (
                format!("state {}", k + 1),
                format!(
                    "{}: U = {:.4e} (stretching {:.4e}, bending {:.4e}), +{:.2}% ({:+.3e}) on {} triangles{lambda}{stable}{finer}; from {}",
                    shape(s),
                    s.energy.total,
                    s.energy.stretching,
                    s.energy.bending,
                    100.0 * s.relative_gap,
                    s.gap_to_lowest,
                    s.triangles,
                    starts.join(", ")
                ),
            )
        })
        .collect()
}

/// Facets beside eq. (theta); a shape with corners but no facets says how many.
fn facets(r: &Record) -> String {
    let a = &r.analytic;
    let defects = match (r.facets, r.corners_deg.len()) {
        (None, n) if n > 0 => format!("; {n} localised defects"),
        _ => String::new(),
    };
    format!(
        "{} / {:.2} (theta_c = {:.2} deg){defects}",
        r.facets.map_or("-".into(), |n| n.to_string()),
        a.sides,
        a.theta_c_deg
    )
}

/// Every start with its energy; the lowest-energy converged one is kept.
fn attempts(r: &Record) -> String {
    r.attempts
        .iter()
        .map(|t| {
            format!(
                "{} (U = {:.4e}{})",
                crate::predict::record::initial_name(&t.initial),
                t.energy_total,
                if t.converged { "" } else { ", not converged" }
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The rows as text lines, `quantity: value`.
pub(crate) fn lines(rows: &[(String, String)]) -> Vec<String> {
    rows.iter().map(|(k, v)| format!("{k}: {v}")).collect()
}
