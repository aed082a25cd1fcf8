//! The DC-motor figures of chapter 8: for the fuzzy-Q-iteration reference, fitted Q-iteration
//! with LLR (Ex. 8.1) and LSPI (Ex. 8.2), the greedy policy `h(α, α̇)` and the Q slice
//! `Q(α, α̇, 0)` as heat maps over the state box, and the controlled trajectory from
//! `[−π, 0]` (α, α̇, u, r over 0.8 s).

use std::f64::consts::PI;

use super::{Evaluated, chattering, ending};
use crate::approx::QApproximator;
use crate::error::Result;
use crate::numeric::{compact as number, first_argmax};
use crate::reference::{Content, Figure, Report};

/// Grid points per axis of the heat maps.
const POINTS: usize = 61;

/// `POINTS` equidistant values from `low` to `high`.
fn axis(low: f64, high: f64) -> Vec<f64> {
    (0..POINTS)
        .map(|i| low + (high - low) * i as f64 / (POINTS - 1) as f64)
        .collect()
}

/// The greedy action values and the values of the action nearest to 0 on the grid of the DC
/// motor's box, `[row = α̇][column = α]`.
fn maps(run: &Evaluated) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, f64) {
    let angles = axis(-PI, PI);
    let velocities = axis(-16.0 * PI, 16.0 * PI);
    let zero = (0..run.actions.len())
        .min_by(|&a, &b| run.actions[a].abs().total_cmp(&run.actions[b].abs()))
        .unwrap_or(0);
    let q = &run.result.q;
    let mut scratch = Default::default();
    let mut values = vec![0.0; q.num_actions()];
    let mut policy = Vec::with_capacity(POINTS);
    let mut slice = Vec::with_capacity(POINTS);
    for &velocity in &velocities {
        let mut policy_row = Vec::with_capacity(POINTS);
        let mut slice_row = Vec::with_capacity(POINTS);
        for &angle in &angles {
            q.q_values(&[angle, velocity], &mut scratch, &mut values);
            policy_row.push(run.actions[first_argmax(&values)]);
            slice_row.push(values[zero]);
        }
        policy.push(policy_row);
        slice.push(slice_row);
    }
    (policy, slice, run.actions[zero])
}

/// The figures of one fit: policy, Q slice, trajectory.
fn fit_figures(report: &mut Report<'_>, id: &str, run: &Evaluated, notes: &str) {
    let (policy, slice, zero) = maps(run);
    let heat = |values, label: &str| Content::HeatMap {
        x_label: "α (rad)".into(),
        y_label: "α̇ (rad/s)".into(),
        x: axis(-PI, PI),
        y: axis(-16.0 * PI, 16.0 * PI),
        values,
        colorbar_label: label.into(),
    };
    let summary = format!(
        "{}: {}; return from [-pi, 0] {}.",
        run.title,
        ending(&run.result),
        number(run.value())
    );
    report.figure(Figure {
        id: format!("{id}-policy"),
        title: format!("{}: greedy policy h(α, α̇)", run.title),
        caption: format!("{notes} {summary}"),
        content: heat(policy, "u (V)"),
    });
    report.figure(Figure {
        id: format!("{id}-q-slice"),
        title: format!("{}: Q(α, α̇, {})", run.title, number(zero)),
        caption: format!(
            "The Q-function's slice at u = {} V. {summary}",
            number(zero)
        ),
        content: heat(slice, "Q"),
    });
    let record = &run.result.test_trajectory;
    let steps = record.actions.len();
    let d = record.dimension.max(1);
    let state = |k: usize| -> Vec<f64> {
        (0..steps)
            .map(|t| record.states[t * d + k.min(d - 1)])
            .collect()
    };
    let (variation, switches) = chattering(&record.actions);
    report.figure(Figure {
        id: format!("{id}-trajectory"),
        title: format!("{}: controlled trajectory from [-π, 0]", run.title),
        caption: format!(
            "{notes} The control's total variation over the 0.8 s is {} V ({switches} \
             switches); the state after 0.8 s is ({}, {}).",
            number(variation),
            number(run.end[0]),
            number(run.end[1])
        ),
        content: Content::Trajectory {
            time_label: "t (s)".into(),
            time: (0..steps)
                .map(|t| t as f64 * run.result.sampling_time)
                .collect(),
            panels: vec![
                ("α (rad)".into(), state(0)),
                ("α̇ (rad/s)".into(), state(1)),
                ("u (V)".into(), record.actions.clone()),
                ("r".into(), record.rewards.clone()),
            ],
        },
    });
}

/// Figures of the reference, fitted QI with LLR and LSPI.
pub(super) fn figures(
    report: &mut Report<'_>,
    reference: &Evaluated,
    llr: &Evaluated,
    lspi: &Evaluated,
) -> Result<()> {
    fit_figures(
        report,
        "fig-8-fuzzy-reference",
        reference,
        "The near-optimal reference: fuzzy Q-iteration on a 201 x 101 grid of pyramidal BFs \
         with the 5 actions; it converges (a contraction) and its policy is bang-bang with a \
         switching curve.",
    );
    fit_figures(
        report,
        "fig-8-1-fitted-llr",
        llr,
        "Ex. 8.1, fitted Q-iteration with LLR on 15000 uniform samples. The notes: an \
         oscillation between two nearby solutions after 63 iterations; the policy chatters.",
    );
    fit_figures(
        report,
        "fig-8-2-lspi",
        lspi,
        "Ex. 8.2, LSPI with 15 x 9 normalized RBFs per action on the same samples, from a \
         constant initial policy. The notes: converges in 12 iterations; a smooth policy \
         without chattering and a small steady-state error from [-pi, 0].",
    );
    Ok(())
}
