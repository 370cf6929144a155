//! Every distinct converged state a prediction found, not only the lowest: the faceted and
//! intermediate regimes have several local minima (polygons with different numbers of sides,
//! eq. theta), and which one a ribbon takes depends on how it nucleates. The user is shown
//! them all, sorted by energy, beside the one the paper's rule (eq. theta) predicts.
//!
//! On a mesh whose cells are longer than a corner is wide, the minima of one side count are
//! themselves many: a thin closed ring's stable states with the same number of facets,
//! reached from seeds buckled differently out of plane, spread over about
//! [`COUNT_SPREAD_RELATIVE`] in U, where on a mesh that resolves the corners they nearly
//! coincide (docs/solver.md, "Faceted rings"). On such a mesh a state of another count that
//! close to the lowest is marked: the mesh's energy does not tell the two apart.

use super::analytic::Analytic;
use super::record::initial_text_list;
use crate::shell::Energy;
use crate::spec::Initial;
use crate::theory::transitions::Regime;
use serde::{Deserialize, Serialize};

/// Two converged states with the same facets and regime whose total energies differ by less
/// than this fraction are one state. Newton stops at |g|/|g0| below its tolerance, so U is
/// converged far closer than this (U's error is quadratic in the gradient's), while distinct
/// minima differ by far more (those of one count by up to a few percent); rotated copies of
/// one polygon agree to round-off.
pub const SAME_STATE_RELATIVE: f64 = 1e-6;

/// The spread in U of the stable minima of one side count of a thin closed ring on a mesh
/// that does not resolve its corners, as a fraction of U: the widest spread measured in
/// docs/solver.md, "Faceted rings", rounded.
pub const COUNT_SPREAD_RELATIVE: f64 = 0.02;

/// One distinct converged state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// The starts that converged to it, in the order they were tried.
    #[serde(with = "initial_text_list")]
    pub initials: Vec<Initial>,
    /// Tubular sections as the classifier counts them (None when not faceted).
    pub facets: Option<usize>,
    /// The classified regime of the state.
    pub regime: Regime,
    /// U and its stretching and bending parts (of the first start that reached it), on
    /// the target mesh.
    pub energy: Energy,
    /// Triangles of the mesh `energy` is on.
    #[serde(default)]
    pub triangles: usize,
    /// The same state re-solved on finer meshes graded at its own corners, coarsest first,
    /// when it was a close call (`solver.rank_refinement`); empty otherwise.
    #[serde(default)]
    pub refined: Vec<Refined>,
    /// U minus the lowest state's U on the target mesh (0 for the lowest there).
    pub gap_to_lowest: f64,
    /// `gap_to_lowest` over the lowest state's U.
    pub relative_gap: f64,
    /// lambda (eq. lambda); null for rings.
    pub overcurvature: Option<f64>,
    /// A strict local minimum (positive definite true Hessian); null when not tested.
    pub stable: Option<bool>,
    /// The lowest-energy state (the one the top-level keys describe when it converged):
    /// by the finest mesh its close competitors were all re-solved on, else the target mesh's.
    pub lowest: bool,
    /// The state the paper's rule predicts: in the faceted regime the polygon with the
    /// rounded number of sides of eq. theta, elsewhere the unfaceted shape.
    pub paper_rule: bool,
    /// A faceted state with another number of facets than the lowest (faceted) one, within
    /// [`COUNT_SPREAD_RELATIVE`] above it ([`State::gap_over`]) on a mesh whose cells are
    /// longer than the corners are wide: as close as the minima of one count lie to each
    /// other there, so that mesh's energy does not decide between the two counts.
    #[serde(default)]
    pub within_count_spread: bool,
}

impl State {
    /// This state's relative gap above `lowest`: on the finest mesh both were re-solved on
    /// (`solver.rank_refinement`) when both converged there, else on the target mesh.
    pub fn gap_over(&self, lowest: &State) -> f64 {
        self.ranked_level(lowest)
            .map_or(self.relative_gap, |l| l.relative_gap)
    }

    /// The triangles of the mesh [`State::gap_over`] compares on.
    fn gap_triangles(&self, lowest: &State) -> usize {
        self.ranked_level(lowest)
            .map_or(self.triangles, |l| l.triangles)
    }

    fn ranked_level(&self, lowest: &State) -> Option<&Refined> {
        self.refined
            .last()
            .filter(|l| l.converged && lowest.refined.len() == self.refined.len())
    }
}

/// Whether the cells of a mesh of `triangles` over a reference area of `area_mm2` (the side
/// of a square of their mean area) are longer than a faceted ribbon's corners are wide
/// (`corner_width_mm`, sqrt(t w)).
pub(crate) fn corners_unresolved(triangles: usize, area_mm2: f64, corner_width_mm: f64) -> bool {
    triangles > 0 && (2.0 * area_mm2 / triangles as f64).sqrt() > corner_width_mm
}

/// Mark the faceted states of another count than the lowest (`states[0]`, faceted) that lie
/// within [`COUNT_SPREAD_RELATIVE`] above it on a mesh that does not resolve the corners of a
/// ribbon of reference area `area_mm2` ([`corners_unresolved`]).
pub(crate) fn mark_close_counts(states: &mut [State], area_mm2: f64, corner_width_mm: f64) {
    let Some((lowest, rest)) = states.split_first_mut() else {
        return;
    };
    lowest.within_count_spread = false;
    for s in rest {
        s.within_count_spread = lowest.facets.is_some()
            && s.facets.is_some()
            && s.facets != lowest.facets
            && s.gap_over(lowest) <= COUNT_SPREAD_RELATIVE
            && corners_unresolved(s.gap_triangles(lowest), area_mm2, corner_width_mm);
    }
}

/// One state re-solved on a finer mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Refined {
    /// Triangles of the finer mesh.
    pub triangles: usize,
    /// U and its parts there.
    pub energy: Energy,
    /// U minus the lowest U among the states re-solved on this level (0 for that one).
    pub relative_gap: f64,
    /// Facets as the classifier counts them there (a state may turn into another).
    pub facets: Option<usize>,
    /// Whether this re-solve converged (the ranking uses converged levels only).
    pub converged: bool,
    /// Newton iterations of this re-solve alone.
    pub iterations: usize,
}

/// A converged solve as the state list needs it.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    pub(crate) initial: Initial,
    pub(crate) facets: Option<usize>,
    pub(crate) regime: Regime,
    pub(crate) energy: Energy,
    pub(crate) overcurvature: Option<f64>,
    pub(crate) stable: Option<bool>,
    pub(crate) triangles: usize,
}

/// The facets the paper's rule predicts: the rounded eq. theta count where the calibrated
/// model says faceted, none elsewhere.
pub fn paper_facets(a: &Analytic) -> Option<usize> {
    (a.regime == Regime::Faceted).then(|| a.sides.round().max(1.0) as usize)
}

/// The sides of the polygon seeds among `attempts`, in the order tried.
pub fn polygon_seeds(attempts: &[super::record::Attempt]) -> Vec<u32> {
    attempts
        .iter()
        .filter_map(|a| match a.initial {
            Initial::Polygon { sides } => Some(sides),
            _ => None,
        })
        .collect()
}

/// Whether a lowest state with `facets` sides sits at the upper edge of the polygon seeds
/// tried (`seeds`, their sides): as many facets as the most-sided seed, or more. The energy
/// of a thin ring can keep falling with more sides past eq. theta's count, so such a state is
/// only the lowest of the seeds tried, and more sides are worth a try (`solver.extra_seeds`).
pub fn at_most_sides_tried(seeds: &[u32], facets: usize) -> bool {
    seeds.iter().max().is_some_and(|&hi| facets >= hi as usize)
}

fn same(a: &Found, b: &State) -> bool {
    let scale = a.energy.total.abs().max(b.energy.total.abs());
    a.facets == b.facets
        && a.regime == b.regime
        && (a.energy.total - b.energy.total).abs() <= SAME_STATE_RELATIVE * scale
}

/// The distinct states of `found` (converged solves, in the order tried), sorted by energy
/// (ties: fewer facets first), with their gaps to the lowest.
pub(crate) fn distinct(found: &[Found], analytic: &Analytic) -> Vec<State> {
    let rule = paper_facets(analytic);
    let mut states: Vec<State> = Vec::new();
    for f in found {
        if let Some(s) = states.iter_mut().find(|s| same(f, s)) {
            s.initials.push(f.initial);
            continue;
        }
        states.push(State {
            initials: vec![f.initial],
            facets: f.facets,
            regime: f.regime,
            energy: f.energy,
            triangles: f.triangles,
            refined: Vec::new(),
            gap_to_lowest: 0.0,
            relative_gap: 0.0,
            overcurvature: f.overcurvature,
            stable: f.stable,
            lowest: false,
            paper_rule: f.facets == rule,
            within_count_spread: false,
        });
    }
    states.sort_by(|a, b| {
        a.energy
            .total
            .total_cmp(&b.energy.total)
            .then(a.facets.cmp(&b.facets))
    });
    let u0 = states.first().map_or(0.0, |s| s.energy.total);
    for (k, s) in states.iter_mut().enumerate() {
        s.lowest = k == 0;
        s.gap_to_lowest = s.energy.total - u0;
        s.relative_gap = if u0 != 0.0 {
            s.gap_to_lowest / u0.abs()
        } else {
            0.0
        };
    }
    states
}

#[cfg(test)]
mod test {
    use super::*;

    fn found(initial: Initial, facets: Option<usize>, total: f64) -> Found {
        Found {
            initial,
            facets,
            regime: if facets.is_some() {
                Regime::Faceted
            } else {
                Regime::Toroidal
            },
            energy: Energy {
                stretching: 0.1 * total,
                bending: 0.9 * total,
                total,
            },
            overcurvature: None,
            stable: Some(true),
            triangles: 3500,
        }
    }

    fn analytic(sides: f64, regime: Regime) -> Analytic {
        Analytic {
            kappa_w: 1.0,
            rtk2: 1.0,
            lambda: 1.0,
            lambda_revolution: None,
            theta_c_rad: 1.0,
            theta_c_deg: 57.3,
            sides,
            transition_width_small_mm: 1.0,
            transition_width_large_mm: 1.0,
            regime,
            faceted_below_rtk2: 1.0,
            faceted_below_thickness_mm: 1.0,
            toroidal_above_thickness_mm: 1.0,
        }
    }

    #[test]
    fn a_lowest_state_with_the_most_sides_tried_is_at_the_edge() {
        assert!(at_most_sides_tried(&[4, 5, 6], 6));
        assert!(at_most_sides_tried(&[6, 4, 5], 8));
        assert!(!at_most_sides_tried(&[4, 5, 6], 5));
        assert!(!at_most_sides_tried(&[], 6));
    }

    #[test]
    fn equal_energies_within_the_tolerance_merge_and_others_sort_by_energy() {
        let p = |sides| Initial::Polygon { sides };
        let f = [
            found(p(6), Some(6), 6.86e-6),
            found(p(7), Some(7), 6.20e-6),
            found(Initial::Flat, Some(7), 6.20e-6 * (1.0 + 1e-9)),
            found(p(8), Some(8), 5.74e-6),
            // Same energy, other facets: a different state.
            found(p(9), Some(9), 5.74e-6),
        ];
        let s = distinct(&f, &analytic(7.13, Regime::Faceted));
        assert_eq!(s.len(), 4);
        let facets: Vec<_> = s.iter().map(|s| s.facets.unwrap()).collect();
        assert_eq!(facets, [8, 9, 7, 6]);
        assert_eq!(s[2].initials, vec![p(7), Initial::Flat]);
        assert!(s[0].lowest && s.iter().skip(1).all(|s| !s.lowest));
        assert!(s[2].paper_rule && s.iter().filter(|s| s.paper_rule).count() == 1);
        assert!((s[3].gap_to_lowest - 1.12e-6).abs() < 1e-15);
        assert!((s[3].relative_gap - 1.12 / 5.74).abs() < 1e-12);
        // A relative difference above the tolerance keeps two states.
        let g = [
            found(p(7), Some(7), 1.0),
            found(p(7), Some(7), 1.0 + 3.0 * SAME_STATE_RELATIVE),
        ];
        assert_eq!(distinct(&g, &analytic(7.0, Regime::Faceted)).len(), 2);
    }

    #[test]
    fn another_count_within_the_spread_of_one_count_is_marked() {
        let p = |sides| Initial::Polygon { sides };
        let f = [
            found(p(7), Some(7), 1.0),
            // Same count as the lowest: a second minimum of it, not a rival count.
            found(Initial::Flat, Some(7), 1.005),
            found(p(8), Some(8), 1.015),
            found(p(6), Some(6), 1.03),
            found(Initial::Toroidal, None, 1.001),
        ];
        // A ring R = 50, w = 10 (area 1000 pi mm^2), corners sqrt(t w) = 0.71 mm wide: the
        // states' 3500 triangles are cells of 1.3 mm.
        let (area, corner) = (1000.0 * std::f64::consts::PI, 0.5f64.sqrt());
        let mut s = distinct(&f, &analytic(7.0, Regime::Faceted));
        mark_close_counts(&mut s, area, corner);
        let marked: Vec<_> = s
            .iter()
            .map(|s| (s.facets, s.within_count_spread))
            .collect();
        assert_eq!(
            marked,
            [
                (Some(7), false),
                (None, false),
                (Some(7), false),
                (Some(8), true),
                (Some(6), false)
            ]
        );
        // On a mesh of cells finer than the corners nothing is marked.
        for st in &mut s {
            st.triangles = 14000;
        }
        mark_close_counts(&mut s, area, corner);
        assert!(s.iter().all(|s| !s.within_count_spread));
        // Nor behind an unfaceted lowest state.
        let g = [
            found(Initial::Toroidal, None, 1.0),
            found(p(3), Some(3), 1.001),
        ];
        let mut t = distinct(&g, &analytic(3.0, Regime::Toroidal));
        mark_close_counts(&mut t, area, corner);
        assert!(t.iter().all(|s| !s.within_count_spread));
    }

    #[test]
    fn outside_the_faceted_regime_the_rule_predicts_the_unfaceted_state() {
        let f = [
            found(Initial::Toroidal, None, 2.0),
            found(Initial::Polygon { sides: 3 }, Some(3), 1.0),
        ];
        let s = distinct(&f, &analytic(3.2, Regime::Toroidal));
        assert_eq!(s[0].facets, Some(3));
        assert!(!s[0].paper_rule && s[1].paper_rule);
    }
}
