//! Distances to the optimum of a finite MDP: `‖Q − Q*‖∞` and the states whose greedy action
//! is not optimal.

use crate::tabular::QTable;

/// `‖Q − Q*‖∞`.
pub fn q_error(q: &QTable, q_star: &QTable) -> f64 {
    q.max_distance(q_star)
}

/// Number of states whose greedy action of `q` (ties to the first action) is not optimal
/// under `q_star`: `Q*(x, h(x)) < max_u Q*(x,u) − tolerance`.
///
/// ```
/// use rlcontrol::tabular::QTable;
/// let q_star = QTable::from_rows(&[[1.0, 2.0], [0.0, 0.0]]);
/// let q = QTable::from_rows(&[[3.0, 1.0], [5.0, 1.0]]);
/// assert_eq!(rlcontrol::eval::wrong_actions(&q, &q_star, 1e-9), 1);
/// ```
pub fn wrong_actions(q: &QTable, q_star: &QTable, tolerance: f64) -> usize {
    (0..q.num_states())
        .filter(|&x| q_star.get(x, q.greedy_action(x)) < q_star.max(x) - tolerance)
        .count()
}
