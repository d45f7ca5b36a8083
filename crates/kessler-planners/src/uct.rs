//! UCT, the child choice the tour and campaign Monte Carlo tree searches share.

/// A child's standing in its parent's choice.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChildStats {
    pub visits: u32,
    /// The sum of its playouts' values.
    pub value: f64,
    /// Its subtree is searched to the end: never chosen again.
    pub exhausted: bool,
}

/// The child (its position in `children`) of largest UCT score, mean value + `exploration`
/// √(ln N / n), an unvisited one first; ties to the earlier child; `None` when every child is
/// exhausted.
pub(crate) fn uct_child(
    parent_visits: u32,
    children: impl IntoIterator<Item = ChildStats>,
    exploration: f64,
) -> Option<usize> {
    let ln_n = f64::from(parent_visits.max(1)).ln();
    let mut pick = None;
    let mut score = f64::NEG_INFINITY;
    for (i, c) in children.into_iter().enumerate() {
        if c.exhausted {
            continue;
        }
        let s = if c.visits == 0 {
            f64::INFINITY
        } else {
            c.value / f64::from(c.visits) + exploration * (ln_n / f64::from(c.visits)).sqrt()
        };
        if s > score {
            score = s;
            pick = Some(i);
        }
    }
    pick
}

/// A tree node as UCT sees it.
pub(crate) trait UctNode {
    fn stats(&self) -> ChildStats;
}

/// The child of `parent` (a node of `tree`, its children's indices in `children`) that UCT
/// picks: [`uct_child`] over their stats.
pub(crate) fn uct_pick<N: UctNode>(
    tree: &[N],
    parent_visits: u32,
    children: &[usize],
    exploration: f64,
) -> Option<usize> {
    let stats = children.iter().map(|&c| tree[c].stats());
    uct_child(parent_visits, stats, exploration).map(|i| children[i])
}
