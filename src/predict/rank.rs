//! Ranking close faceted states on a finer mesh. The polygons a thin ring can take (eq. theta)
//! lie a few percent apart in U, about as far as the target mesh's own error on their
//! corners, which are `sqrt(t w)` wide ("Shape transitions"): each mesh can favour another
//! state. So the states within `solver.rank_within` of the lowest (at most
//! [`MAX_CONTENDERS`]) are re-solved on finer meshes (`solver.rank_refinement`, factors of
//! the target's triangles), each graded at the state's own corners and started from its own
//! solution carried over ([`crate::shell::solve_prolonged`]), and ranked by the finest level
//! they all converged on ([`order`] says what happens to one that does not converge). A
//! clear winner needs no re-solve.

use super::regrade::OnMesh;
use super::resolve::Inputs;
use super::solve::{classify_solution, ProgressFn};
use super::states::{Refined, State};
use crate::shell;
use crate::spec::Initial;
use crate::theory::transitions::Regime;
use rayon::prelude::*;

/// The most close states re-solved (each is one solve per level).
pub const MAX_CONTENDERS: usize = 3;

/// The close calls among `states` (sorted by U on the target mesh): the lowest and the
/// faceted states within `within` (relative) of it, at most [`MAX_CONTENDERS`]; none unless
/// the lowest is faceted and has a competitor.
pub fn contenders(states: &[State], within: f64) -> Vec<usize> {
    let close: Vec<usize> = states
        .iter()
        .enumerate()
        .filter(|(_, s)| s.regime == Regime::Faceted && s.relative_gap <= within)
        .map(|(k, _)| k)
        .take(MAX_CONTENDERS)
        .collect();
    if close.len() >= 2 && close[0] == 0 {
        close
    } else {
        Vec::new()
    }
}

/// Re-solve the close states of `states` on the finer meshes and reorder the list by the
/// finest level every one of them converged on (the others follow in their target-mesh
/// order). `solved` holds the target-mesh solution of each converged faceted start. Returns
/// the first start of the new lowest state when it is not the target mesh's lowest.
pub(crate) fn rank(
    i: &Inputs,
    states: &mut Vec<State>,
    solved: &[(Initial, OnMesh)],
    progress: Option<ProgressFn>,
) -> Option<Initial> {
    if i.rank_refinement.is_empty() {
        return None;
    }
    let picks = contenders(states, i.rank_within);
    let ladders: Vec<(usize, Vec<Refined>)> = picks
        .par_iter()
        .filter_map(|&k| {
            let (_, on) = solved.iter().find(|(c, _)| *c == states[k].initials[0])?;
            Some((k, ladder(i, on, progress)))
        })
        .collect();
    if ladders.len() < 2 {
        return None;
    }
    for (k, l) in &ladders {
        states[*k].refined = l.clone();
    }
    order(states, &ladders.iter().map(|(k, _)| *k).collect::<Vec<_>>())
}

/// Fill each contender's per-level gaps and move the contenders, sorted by the deepest level
/// all of them converged on, to the front. A contender that did not converge on the first
/// finer level is unresolved: it is left out of the ranking and follows the ranked ones,
/// unless its energy there is already below the best converged one (Newton only lowers U,
/// so it would end lower still), in which case no verdict is given. Returns the new
/// lowest's first start when it changed.
pub fn order(states: &mut Vec<State>, contenders: &[usize]) -> Option<Initial> {
    let converged_levels = |s: &State| s.refined.iter().take_while(|r| r.converged).count();
    let levels = contenders
        .iter()
        .map(|&k| states[k].refined.len())
        .max()
        .unwrap_or(0);
    for level in 0..levels {
        let u0 = contenders
            .iter()
            .filter_map(|&k| states[k].refined.get(level))
            .filter(|r| r.converged)
            .map(|r| r.energy.total)
            .fold(f64::INFINITY, f64::min);
        for &k in contenders {
            if let Some(r) = states[k].refined.get_mut(level) {
                r.relative_gap = (r.energy.total - u0) / u0.abs();
            }
        }
    }
    let (resolved, unresolved): (Vec<usize>, Vec<usize>) = contenders
        .iter()
        .partition(|&&k| converged_levels(&states[k]) > 0);
    if resolved.len() < 2 {
        return None;
    }
    let best_first_level = resolved
        .iter()
        .map(|&k| states[k].refined[0].energy.total)
        .fold(f64::INFINITY, f64::min);
    let lower_unconverged = unresolved.iter().any(|&k| {
        states[k]
            .refined
            .first()
            .is_some_and(|r| r.energy.total < best_first_level)
    });
    if lower_unconverged {
        return None;
    }
    let depth = resolved
        .iter()
        .map(|&k| converged_levels(&states[k]))
        .min()
        .unwrap_or(0);
    let first = states[0].initials[0];
    let mut ranked: Vec<State> = resolved.iter().map(|&k| states[k].clone()).collect();
    let u = |s: &State| s.refined[depth - 1].energy.total;
    ranked.sort_by(|a, b| u(a).total_cmp(&u(b)).then(a.facets.cmp(&b.facets)));
    ranked.extend(unresolved.iter().map(|&k| states[k].clone()));
    let rest = states
        .iter()
        .enumerate()
        .filter(|(k, _)| !contenders.contains(k))
        .map(|(_, s)| s.clone());
    ranked.extend(rest);
    for (k, s) in ranked.iter_mut().enumerate() {
        s.lowest = k == 0;
    }
    *states = ranked;
    (states[0].initials[0] != first).then_some(states[0].initials[0])
}

/// One state re-solved on each finer level in turn, each graded at the corners the previous
/// level's solution has, until a level does not converge or cannot be solved.
fn ladder(i: &Inputs, from: &OnMesh, progress: Option<ProgressFn>) -> Vec<Refined> {
    let p = &i.problem;
    let mut out = Vec::new();
    let mut prev = from.clone();
    for &factor in &i.rank_refinement {
        let corners = classify_solution(&prev.sol, p.span, p.mid_radius_mm, p.width_mm).corners_rad;
        let mut options = shell::regrading(&prev.options);
        options.target_triangles = (factor * i.options.target_triangles as f64).round() as usize;
        // Cells of a given size: the same factor in count, so 1/sqrt(factor) in size.
        options.mesh_size_mm = i.options.mesh_size_mm.map(|h| h / factor.sqrt());
        let previous = (&prev.sol, &prev.options, prev.graded_at.as_slice());
        let Ok(sol) = shell::solve_prolonged(p, previous, &options, &corners, progress) else {
            break;
        };
        let cls = classify_solution(&sol, p.span, p.mid_radius_mm, p.width_mm);
        out.push(Refined {
            triangles: sol.triangles,
            energy: sol.energy,
            relative_gap: 0.0,
            facets: cls.facets,
            converged: sol.converged,
            iterations: sol.iterations - prev.sol.iterations,
        });
        if !sol.converged {
            break;
        }
        prev = OnMesh {
            sol,
            options,
            graded_at: corners,
        };
    }
    out
}

#[cfg(test)]
mod test {
    use super::*;
    use crate::shell::Energy;

    fn energy(total: f64) -> Energy {
        Energy {
            stretching: 0.2 * total,
            bending: 0.8 * total,
            total,
        }
    }

    fn state(sides: u32, total: f64, u0: f64, fine: &[(f64, bool)]) -> State {
        State {
            initials: vec![Initial::Polygon { sides }],
            facets: Some(sides as usize),
            regime: Regime::Faceted,
            energy: energy(total),
            triangles: 3500,
            refined: fine
                .iter()
                .enumerate()
                .map(|(l, &(u, converged))| Refined {
                    triangles: 3500 << (l + 1),
                    energy: energy(u),
                    relative_gap: 0.0,
                    facets: Some(sides as usize),
                    converged,
                    iterations: 10,
                })
                .collect(),
            gap_to_lowest: total - u0,
            relative_gap: (total - u0) / u0,
            overcurvature: None,
            stable: Some(true),
            lowest: false,
            paper_rule: false,
            within_count_spread: false,
        }
    }

    #[test]
    fn only_close_faceted_states_behind_a_faceted_lowest_are_contenders() {
        let s = [
            state(5, 1.00, 1.0, &[]),
            state(6, 1.03, 1.0, &[]),
            state(7, 1.04, 1.0, &[]),
            state(8, 1.045, 1.0, &[]),
            state(4, 1.20, 1.0, &[]),
        ];
        assert_eq!(contenders(&s, 0.05), [0, 1, 2]);
        // A clear winner has no competitor to re-solve.
        assert!(contenders(&s, 0.01).is_empty());
        let mut t = s.clone();
        t[0].regime = Regime::Toroidal;
        t[0].facets = None;
        assert!(contenders(&t, 0.05).is_empty());
    }

    #[test]
    fn the_finest_level_all_converged_on_ranks_and_the_rest_keep_their_order() {
        let mut s = vec![
            state(5, 1.00, 1.0, &[(1.10, true), (1.20, true)]),
            state(6, 1.02, 1.0, &[(1.05, true), (1.15, false)]),
            state(7, 1.04, 1.0, &[(1.08, true), (1.12, true)]),
            state(4, 1.30, 1.0, &[]),
        ];
        s[0].lowest = true;
        let win = order(&mut s, &[0, 1, 2]);
        // The 6-gon did not converge on the second level: the first one ranks.
        let sides: Vec<_> = s.iter().map(|s| s.facets.unwrap()).collect();
        assert_eq!(sides, [6, 7, 5, 4]);
        assert_eq!(win, Some(Initial::Polygon { sides: 6 }));
        assert!(s[0].lowest && s.iter().skip(1).all(|s| !s.lowest));
        // Gaps per level, among the converged re-solves of that level.
        assert_eq!(s[0].refined[0].relative_gap, 0.0);
        assert!((s[2].refined[0].relative_gap - (1.10 / 1.05 - 1.0)).abs() < 1e-12);
        assert!((s[2].refined[1].relative_gap - (1.20 / 1.12 - 1.0)).abs() < 1e-12);
        // The target mesh's gaps are kept as they were.
        assert!((s[2].relative_gap - 0.0).abs() < 1e-12);
        // With no level converged by all, the target mesh's order stands.
        let mut t = vec![
            state(5, 1.00, 1.0, &[(1.10, false)]),
            state(6, 1.02, 1.0, &[(1.05, true)]),
        ];
        assert_eq!(order(&mut t, &[0, 1]), None);
        assert_eq!(t[0].facets, Some(5));
    }

    #[test]
    fn a_state_unconverged_on_the_first_finer_level_is_left_out_unless_already_lower() {
        // The R/w = 8 ring on equal columns: 9, 8, 7 sides on the target mesh; on the finer
        // levels the 9-gon stops short, above the converged 8-gon.
        let ring = |u9: f64| {
            vec![
                state(9, 6.0272, 6.0272, &[(u9, false)]),
                state(8, 6.0969, 6.0272, &[(7.6169, true), (7.6770, false)]),
                state(7, 6.2787, 6.0272, &[(7.7344, true), (7.7293, true)]),
            ]
        };
        let mut s = ring(7.7037);
        assert_eq!(
            order(&mut s, &[0, 1, 2]),
            Some(Initial::Polygon { sides: 8 })
        );
        let sides: Vec<_> = s.iter().map(|s| s.facets.unwrap()).collect();
        assert_eq!(sides, [8, 7, 9]);
        assert!(s[0].lowest && !s[2].lowest);
        // Already below the best converged state while unconverged: no verdict.
        let mut t = ring(7.60);
        assert_eq!(order(&mut t, &[0, 1, 2]), None);
        assert_eq!(t[0].facets, Some(9));
    }
}
