//! Nucleation further out: the polygon seeds span the rounded eq. theta count n by one side
//! either way, but on thin rings the energy can keep falling past the last seed (a shape
//! with more, shorter facets). When the lowest converged state has as many facets as the
//! most-sided seed (or as few as the least-sided one), one more seed beyond it is solved,
//! until the lowest state is inside the seeds tried or the bound is reached.

use crate::spec::Initial;

/// Seeds a prediction adds beyond those nucleation chose, at most: with the n - 1 .. n + 1
/// band this reaches n + 5 (or n - 5), well past where eq. theta puts the minimum.
pub(crate) const FURTHER_OUT_MAX: usize = 4;

/// The polygon seed one side beyond those `tried`, on the side where the lowest converged
/// state (`lowest_facets`) sits at the edge; None when it lies inside, when no polygon was
/// tried, or below the fewest sides a span can take (3 for a ring, 1 for an arc).
pub(crate) fn further_out(
    tried: &[Initial],
    lowest_facets: Option<usize>,
    closed: bool,
) -> Option<Initial> {
    let sides = tried.iter().filter_map(|i| match i {
        Initial::Polygon { sides } => Some(*sides),
        _ => None,
    });
    let hi = sides.clone().max()?;
    let lo = sides.min()?;
    let n = u32::try_from(lowest_facets?).ok()?;
    let fewest = if closed { 3 } else { 1 };
    if n >= hi {
        Some(Initial::Polygon { sides: hi + 1 })
    } else if n <= lo && lo > fewest {
        Some(Initial::Polygon { sides: lo - 1 })
    } else {
        None
    }
}

#[cfg(test)]
mod test {
    use super::*;

    fn polygons(s: &[u32]) -> Vec<Initial> {
        let mut v = vec![Initial::Flat];
        v.extend(s.iter().map(|&sides| Initial::Polygon { sides }));
        v
    }

    #[test]
    fn the_lowest_state_at_the_edge_asks_for_one_more_side_that_way() {
        let p = |sides| Some(Initial::Polygon { sides });
        assert_eq!(further_out(&polygons(&[6, 7, 8]), Some(8), true), p(9));
        assert_eq!(further_out(&polygons(&[6, 7, 8, 9]), Some(8), true), None);
        assert_eq!(further_out(&polygons(&[6, 7, 8]), Some(6), true), p(5));
        assert_eq!(further_out(&polygons(&[6, 7, 8]), Some(7), true), None);
        // A ring has at least three sides; an arc one section.
        assert_eq!(further_out(&polygons(&[3, 4, 5]), Some(3), true), None);
        assert_eq!(further_out(&polygons(&[3, 4, 5]), Some(3), false), p(2));
        // Unfaceted lowest state, or no polygon seeds: nothing further.
        assert_eq!(further_out(&polygons(&[6, 7, 8]), None, true), None);
        assert_eq!(further_out(&polygons(&[]), Some(8), true), None);
    }
}
