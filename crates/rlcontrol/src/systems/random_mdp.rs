//! Random sparse MDPs for scaling studies and property tests.
//!
//! Every row `(x, u)` has `successors` distinct next states drawn uniformly, probabilities
//! proportional to independent uniform weights in `(0, 1]`, and rewards uniform in `[0, 1)`.
//! States are generated in blocks of [`BLOCK`] with a generator seeded from `(seed, block)`,
//! in parallel, so the model depends on the seed only, never on the thread count.

use rand::RngExt;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::mdp::{FiniteMdp, TransitionTable};
use crate::random::{derive_seed, seeded};

/// States generated per seeded block.
pub const BLOCK: usize = 1024;

/// A random sparse MDP with `states` states, `actions` actions and `successors` next states per row.
///
/// ```
/// let mdp = rlcontrol::systems::random_mdp(100, 4, 8, 7, 0.95).unwrap();
/// assert_eq!(mdp.num_entries(), 100 * 4 * 8);
/// ```
pub fn random_mdp(
    states: usize,
    actions: usize,
    successors: usize,
    seed: u64,
    gamma: f64,
) -> Result<FiniteMdp> {
    if states == 0 {
        return Err(Error::setting("states", states, "at least 1"));
    }
    if actions == 0 {
        return Err(Error::setting("actions", actions, "at least 1"));
    }
    if successors == 0 || successors > states {
        return Err(Error::setting(
            "successors",
            successors,
            &format!("between 1 and the number of states ({states})"),
        ));
    }
    let entries = states.saturating_mul(actions).saturating_mul(successors);
    TransitionTable::ensure_fits(
        "states × actions × successors",
        format!("{states} × {actions} × {successors}"),
        states,
        actions,
        entries,
    )?;
    // Both products are at most `entries`, which fits in memory.
    let per_state = actions * successors;
    let mut next = vec![0u32; entries];
    let mut probability = vec![0.0f64; entries];
    let mut reward = vec![0.0f64; entries];
    next.par_chunks_mut(BLOCK * per_state)
        .zip(probability.par_chunks_mut(BLOCK * per_state))
        .zip(reward.par_chunks_mut(BLOCK * per_state))
        .enumerate()
        .for_each(|(block, ((next, probability), reward))| {
            let mut rng = seeded(derive_seed(seed, block as u64));
            for row in 0..next.len() / successors {
                let range = row * successors..(row + 1) * successors;
                let row_next = &mut next[range.clone()];
                if successors <= 32 {
                    // Rejection against the few already drawn: no allocation.
                    let mut filled = 0;
                    while filled < successors {
                        let candidate = rng.random_range(0..states) as u32;
                        if !row_next[..filled].contains(&candidate) {
                            row_next[filled] = candidate;
                            filled += 1;
                        }
                    }
                } else {
                    let chosen = rand::seq::index::sample(&mut rng, states, successors);
                    for (slot, x) in row_next.iter_mut().zip(chosen.iter()) {
                        *slot = x as u32;
                    }
                }
                let weights = &mut probability[range.clone()];
                let mut total = 0.0;
                for w in weights.iter_mut() {
                    *w = 1.0 - rng.random::<f64>();
                    total += *w;
                }
                for w in weights.iter_mut() {
                    *w /= total;
                }
                for r in &mut reward[range] {
                    *r = rng.random::<f64>();
                }
            }
        });
    let row_start = (0..=states * actions).map(|r| r * successors).collect();
    FiniteMdp::new(
        TransitionTable {
            states,
            actions,
            row_start,
            next,
            probability,
            reward,
        },
        gamma,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_model() {
        let a = random_mdp(3000, 2, 3, 5, 0.9).unwrap();
        let b = random_mdp(3000, 2, 3, 5, 0.9).unwrap();
        assert_eq!(a.next, b.next);
        assert_eq!(a.probability, b.probability);
        let c = random_mdp(3000, 2, 3, 6, 0.9).unwrap();
        assert_ne!(a.next, c.next);
    }

    #[test]
    fn successors_are_distinct() {
        let mdp = random_mdp(10, 3, 10, 1, 0.9).unwrap();
        for x in 0..10 {
            for u in 0..3 {
                let mut next = mdp.row(x, u).next.to_vec();
                next.sort_unstable();
                assert_eq!(next, (0..10).collect::<Vec<u32>>());
            }
        }
        assert!(random_mdp(10, 3, 11, 1, 0.9).is_err());
    }
}
