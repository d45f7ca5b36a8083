//! One depth of a beam search, the step the tour, campaign and fleet beams share: of the
//! children of a depth, the best-ranked of each key — a partial plan's visited set and where it
//! stands: two that reached the same place having visited the same set differ only in what
//! they spent, and the better one dominates — then the `width` best of those, in rank order.
//!
//! The kinds differ in what they rank by (a tour by its arrival time, a campaign by weight and
//! the resources used, a fleet's chain by its estimated cost) and in what they keep beside the
//! beam (the incumbent, the shortlist of missions); the depth itself is this function.

use std::cmp::Ordering;
use std::collections::HashSet;
use std::hash::Hash;

/// The next beam from `children`: sorted by `rank` (a stable sort, so equal ranks keep their
/// order), the first of each `key` kept (`None`: never merged), at most `width`. The keys are
/// computed in rank order and only until the beam is full.
pub(crate) fn next_depth<T, K: Eq + Hash>(
    mut children: Vec<T>,
    width: usize,
    mut key: impl FnMut(&T) -> Option<K>,
    rank: impl Fn(&T, &T) -> Ordering,
) -> Vec<T> {
    children.sort_by(rank);
    let mut seen: HashSet<K> = HashSet::new();
    let mut kept = Vec::with_capacity(width.min(children.len()));
    for child in children {
        if kept.len() == width {
            break;
        }
        let fresh = match key(&child) {
            Some(k) => seen.insert(k),
            None => true,
        };
        if fresh {
            kept.push(child);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_of_each_key_and_at_most_width_in_rank_order() {
        // (key, rank): the best of key 1 is rank 2, of key 2 rank 1; key 3 has no room.
        let children = vec![(1, 5), (2, 1), (1, 2), (3, 9), (2, 7)];
        let kept = next_depth(children.clone(), 2, |c| Some(c.0), |a, b| a.1.cmp(&b.1));
        assert_eq!(kept, vec![(2, 1), (1, 2)]);
        let kept = next_depth(children.clone(), 10, |c| Some(c.0), |a, b| a.1.cmp(&b.1));
        assert_eq!(kept, vec![(2, 1), (1, 2), (3, 9)]);
        // Unmerged: every child competes.
        let kept = next_depth(children, 3, |_| None::<u8>, |a, b| a.1.cmp(&b.1));
        assert_eq!(kept, vec![(2, 1), (1, 2), (1, 5)]);
    }

    #[test]
    fn equal_ranks_keep_their_order() {
        let kept = next_depth(
            vec![(1, 0), (2, 0), (3, 0)],
            2,
            |_| None::<u8>,
            |a, b| a.1.cmp(&b.1),
        );
        assert_eq!(kept, vec![(1, 0), (2, 0)]);
    }
}
