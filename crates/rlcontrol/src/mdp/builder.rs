//! [`FiniteMdpBuilder`]: a finite MDP from transitions given one by one, in any order.

use super::{FiniteMdp, TransitionTable};
use crate::error::{ModelError, Result};

/// Collects transitions in any order and builds a [`FiniteMdp`]; for hand-built models.
///
/// Large generated models should fill a [`TransitionTable`] row by row instead.
#[derive(Debug, Clone)]
pub struct FiniteMdpBuilder {
    states: usize,
    actions: usize,
    entries: Vec<(usize, usize, f64, f64)>,
    out_of_range: Option<(usize, usize)>,
}

impl FiniteMdpBuilder {
    /// A builder for `states` states and `actions` actions.
    pub fn new(states: usize, actions: usize) -> Self {
        FiniteMdpBuilder {
            states,
            actions,
            entries: Vec::new(),
            out_of_range: None,
        }
    }

    /// Adds the transition `state --action--> next` with `probability` and `reward`.
    pub fn transition(
        &mut self,
        state: usize,
        action: usize,
        next: usize,
        probability: f64,
        reward: f64,
    ) -> &mut Self {
        if state >= self.states || action >= self.actions {
            self.out_of_range.get_or_insert((state, action));
        } else {
            self.entries
                .push((state * self.actions + action, next, probability, reward));
        }
        self
    }

    /// Validates and builds the MDP with discount `gamma`.
    pub fn build(&self, gamma: f64) -> Result<FiniteMdp> {
        if let Some((state, action)) = self.out_of_range {
            return Err(ModelError::Malformed(format!(
                "transition from state {state}, action {action} outside the {} × {} table",
                self.states, self.actions
            ))
            .into());
        }
        TransitionTable::ensure_fits(
            "states × actions",
            format!("{} × {}", self.states, self.actions),
            self.states,
            self.actions,
            self.entries.len(),
        )?;
        let mut entries = self.entries.clone();
        entries.sort_by_key(|e| e.0);
        let rows = self.states * self.actions;
        let mut table = TransitionTable {
            states: self.states,
            actions: self.actions,
            row_start: Vec::with_capacity(rows + 1),
            next: Vec::with_capacity(entries.len()),
            probability: Vec::with_capacity(entries.len()),
            reward: Vec::with_capacity(entries.len()),
        };
        let mut j = 0;
        for row in 0..rows {
            table.row_start.push(table.next.len());
            while j < entries.len() && entries[j].0 == row {
                let (_, next, p, r) = entries[j];
                // Out-of-range successors are reported by validation, not truncated here.
                table.next.push(u32::try_from(next).unwrap_or(u32::MAX));
                table.probability.push(p);
                table.reward.push(r);
                j += 1;
            }
        }
        table.row_start.push(table.next.len());
        FiniteMdp::new(table, gamma)
    }
}
