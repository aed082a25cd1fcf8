//! Table 3.2 in full: every iterate `Q^h_τ` of the four policy evaluations of Ex. 3.2 (the
//! check table of `exact_dp.rs` shows the converged `Q^h` only), swept with the library's
//! Bellman kernel ([`bellman_policy`]) for the policies the library's policy iteration
//! produces, beside the notes' rows.

use super::agrees;
use crate::dp::{EvaluationMethod, PolicyIteration, bellman_policy};
use crate::error::Result;
use crate::reference::{Figure, Report};
use crate::solver::Solver;
use crate::systems::cleaning_robot;
use crate::tabular::QTable;

/// The notes' Table 3.2: for each evaluated policy, its iterates `Q_1, Q_2, …` as
/// `Q(x,−1);Q(x,+1)` for `x = 0 … 5` (`Q_0 = 0` is not repeated).
const NOTES: [&[&str]; 4] = [
    &[
        "0;0 1;0 0;0 0;0 0;5 0;0",
        "0;0 1;0 0.5;0 0;0 0;5 0;0",
        "0;0 1;0.25 0.5;0 0.25;0 0;5 0;0",
        "0;0 1;0.25 0.5;0.125 0.25;0 0.125;5 0;0",
        "0;0 1;0.25 0.5;0.125 0.25;0.0625 0.125;5 0;0",
        "0;0 1;0.25 0.5;0.125 0.25;0.0625 0.125;5 0;0",
    ],
    &[
        "0;0 1;0 0;0 0;0 0;5 0;0",
        "0;0 1;0 0.5;0 0;2.5 0;5 0;0",
        "0;0 1;0.25 0.5;0 0.25;2.5 0;5 0;0",
        "0;0 1;0.25 0.5;0.125 0.25;2.5 0.125;5 0;0",
        "0;0 1;0.25 0.5;0.125 0.25;2.5 0.125;5 0;0",
    ],
    &[
        "0;0 1;0 0;0 0;0 0;5 0;0",
        "0;0 1;0 0.5;0 0;2.5 0;5 0;0",
        "0;0 1;0.25 0.5;1.25 0.25;2.5 1.25;5 0;0",
        "0;0 1;0.25 0.5;1.25 0.25;2.5 1.25;5 0;0",
    ],
    &[
        "0;0 1;0 0;0 0;0 0;5 0;0",
        "0;0 1;0 0.5;0 0;2.5 0;5 0;0",
        "0;0 1;0 0.5;1.25 0;2.5 1.25;5 0;0",
        "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
        "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0",
    ],
];

/// The notes' policies `h_0 … h_4` on states 1–4 (Ex. 3.2; the signs are those of the text).
const NOTES_POLICIES: [&str; 5] = [
    "-1 -1 -1 -1",
    "-1 -1 -1 +1",
    "-1 -1 +1 +1",
    "-1 +1 +1 +1",
    "-1 +1 +1 +1",
];

/// The most sweeps of one evaluation (the robot's evaluations take at most 6).
const MAX_SWEEPS: usize = 100;

fn cells(q: &QTable) -> String {
    (0..q.num_states())
        .map(|x| q.row_text(x))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Table 3.2 with every iterate, pushed as one table.
pub(in crate::reference) fn figures(report: &mut Report<'_>) -> Result<()> {
    let robot = cleaning_robot();
    let pi = PolicyIteration {
        evaluation: EvaluationMethod::Iterative {
            tolerance: 0.0,
            max_sweeps: 1000,
        },
        initial_policy: Some(vec![0; 6]),
        ..PolicyIteration::default()
    }
    .solve(&robot)?;
    let mut rows = Vec::new();
    let (mut same, mut total) = (0, 0);
    let mut sweep_counts = Vec::new();
    let label = |h: &[usize]| -> String {
        h[1..5]
            .iter()
            .map(|&u| robot.action_label(u))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for (l, policy) in pi.policies.iter().enumerate() {
        let shown = label(policy);
        let notes_policy = NOTES_POLICIES.get(l).copied().unwrap_or("");
        total += 1;
        same += usize::from(shown == notes_policy);
        rows.push(vec![
            format!("h{l}"),
            format!("* {shown} *"),
            notes_policy.to_string(),
            agrees(shown == notes_policy),
        ]);
        let Some(&notes) = NOTES.get(l) else {
            continue; // the last policy, equal to the one before, is not evaluated again
        };
        let mut q = QTable::zeros(robot.num_states(), robot.num_actions());
        let mut sweeps = 0;
        loop {
            let next = bellman_policy(&robot, &q, policy)?;
            sweeps += 1;
            let text = cells(&next);
            let notes_row = notes.get(sweeps - 1).copied().unwrap_or("-");
            total += 1;
            same += usize::from(text == notes_row);
            rows.push(vec![
                format!("  Q^h{l}_{sweeps}"),
                text.clone(),
                notes_row.to_string(),
                agrees(text == notes_row),
            ]);
            let converged = next == q;
            q = next;
            if converged || sweeps >= MAX_SWEEPS {
                break;
            }
        }
        sweep_counts.push(sweeps);
    }
    let solver_sweeps = pi.evaluation_sweeps.clone();
    report.figure(Figure::table(
        "table-3-2-policy-evaluation-iterates",
        "Table 3.2: policy iteration on the cleaning robot, every evaluation iterate",
        format!(
            "Each policy h_l of the library's policy iteration (from h0 = -1, gamma = 0.5) \
             evaluated by sweeps Q_(tau+1) = T^h(Q_tau) of the library's Bellman kernel from \
             Q_0 = 0 until a sweep changes nothing; cells Q(x,-1);Q(x,+1) for x = 0 ... 5. The \
             notes: 6, 5, 4 and 5 sweeps. Regenerated: {} sweeps ({} by the solver's own \
             count); {same} of {total} rows are the notes'.",
            sweep_counts
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            if sweep_counts == solver_sweeps {
                "the same"
            } else {
                "DIFFERENT"
            }
        ),
        &["", "computed", "the notes", "as in the notes"],
        rows,
    ));
    Ok(())
}
