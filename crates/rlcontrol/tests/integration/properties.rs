//! Property tests of exact DP and of model validation on small random finite MDPs.
//!
//! Every model is drawn by [`model`]: 1–7 states, 1–4 actions, 1–3 successors per row (drawn
//! with replacement, so a row may name the same successor twice) whose probabilities are
//! normalized positive weights, rewards in `[−10, 10]` and `γ ∈ [0, 0.95]`.

use proptest::prelude::*;
use rlcontrol::dp::{
    EvaluationMethod, FixedPolicy, PolicyEvaluation, PolicyIteration, QIteration,
    bellman_optimality, bellman_policy,
};
use rlcontrol::mdp::{FiniteMdp, PROBABILITY_TOLERANCE, TransitionTable};
use rlcontrol::solver::{Solver, Termination};
use rlcontrol::tabular::QTable;
use rlcontrol::{Error, ModelError};

/// A generated valid model: the table it was built from, its discount and the built MDP.
#[derive(Debug, Clone)]
struct Model {
    table: TransitionTable,
    gamma: f64,
    mdp: FiniteMdp,
}

impl Model {
    fn states(&self) -> usize {
        self.table.states
    }

    fn actions(&self) -> usize {
        self.table.actions
    }
}

/// One row: `(next state, positive weight, reward)` per successor.
type RawRow = Vec<(usize, f64, f64)>;

fn table_from_rows(states: usize, actions: usize, rows: &[RawRow]) -> TransitionTable {
    let mut table = TransitionTable {
        states,
        actions,
        ..TransitionTable::default()
    };
    for row in rows {
        table.row_start.push(table.next.len());
        let total: f64 = row.iter().map(|e| e.1).sum();
        for &(next, weight, reward) in row {
            table.next.push(next as u32);
            table.probability.push(weight / total);
            table.reward.push(reward);
        }
    }
    table.row_start.push(table.next.len());
    table
}

/// Small valid finite MDPs.
fn model() -> impl Strategy<Value = Model> {
    (1usize..=7, 1usize..=4)
        .prop_flat_map(|(states, actions)| {
            let row = prop::collection::vec((0..states, 0.001f64..=1.0, -10.0f64..=10.0), 1..=3);
            (
                Just(states),
                Just(actions),
                prop::collection::vec(row, states * actions),
                0.0f64..=0.95,
            )
        })
        .prop_map(|(states, actions, rows, gamma)| {
            let table = table_from_rows(states, actions, &rows);
            let mdp = FiniteMdp::new(table.clone(), gamma)
                .unwrap_or_else(|e| panic!("the generator made an invalid model: {e}"));
            Model { table, gamma, mdp }
        })
}

/// A Q-table of the model's shape with values in `[−50, 50]`.
fn q_table(states: usize, actions: usize) -> impl Strategy<Value = QTable> {
    prop::collection::vec(-50.0f64..=50.0, states * actions)
        .prop_map(move |values| QTable::from_values(states, actions, values).unwrap())
}

/// A deterministic policy of the model's shape.
fn policy(states: usize, actions: usize) -> impl Strategy<Value = Vec<usize>> {
    prop::collection::vec(0..actions, states)
}

/// A model with two Q-tables and a policy of its shape.
fn model_with_tables() -> impl Strategy<Value = (Model, QTable, QTable, Vec<usize>)> {
    model().prop_flat_map(|m| {
        let (s, a) = (m.states(), m.actions());
        (Just(m), q_table(s, a), q_table(s, a), policy(s, a))
    })
}

/// A model with a policy of its shape.
fn model_with_policy() -> impl Strategy<Value = (Model, Vec<usize>)> {
    model().prop_flat_map(|m| {
        let (s, a) = (m.states(), m.actions());
        (Just(m), policy(s, a))
    })
}

fn max_norm(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn exact() -> PolicyEvaluation {
    PolicyEvaluation {
        method: EvaluationMethod::Exact,
        ..Default::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// `‖T Q − T Q'‖∞ ≤ γ ‖Q − Q'‖∞` for the optimality operator of Q-iteration.
    #[test]
    fn optimality_operator_is_a_gamma_contraction((m, q1, q2, _) in model_with_tables()) {
        let t1 = bellman_optimality(&m.mdp, &q1).unwrap();
        let t2 = bellman_optimality(&m.mdp, &q2).unwrap();
        prop_assert_eq!((t1.num_states(), t1.num_actions()), (m.states(), m.actions()));
        let before = q1.max_distance(&q2);
        let after = t1.max_distance(&t2);
        prop_assert!(
            after <= m.gamma * before + 1e-12,
            "‖TQ − TQ'‖ = {after} > γ ‖Q − Q'‖ = {} (γ = {})",
            m.gamma * before,
            m.gamma
        );
    }

    /// `‖T^h Q − T^h Q'‖∞ ≤ γ ‖Q − Q'‖∞` for the operator of a random policy `h`.
    #[test]
    fn policy_operator_is_a_gamma_contraction((m, q1, q2, h) in model_with_tables()) {
        let t1 = bellman_policy(&m.mdp, &q1, &h).unwrap();
        let t2 = bellman_policy(&m.mdp, &q2, &h).unwrap();
        let before = q1.max_distance(&q2);
        let after = t1.max_distance(&t2);
        prop_assert!(
            after <= m.gamma * before + 1e-12,
            "‖T^h Q − T^h Q'‖ = {after} > γ ‖Q − Q'‖ = {} (γ = {})",
            m.gamma * before,
            m.gamma
        );
    }

    /// The operators compute `r̄(x,u) + γ Σ f̃(x,u,x') V(x')` entry by entry.
    #[test]
    fn operators_follow_their_definition((m, q, _, h) in model_with_tables()) {
        let optimal = bellman_optimality(&m.mdp, &q).unwrap();
        let of_policy = bellman_policy(&m.mdp, &q, &h).unwrap();
        for x in 0..m.states() {
            for u in 0..m.actions() {
                let row = m.mdp.row(x, u);
                let (mut best, mut follow) = (0.0, 0.0);
                for ((&next, &p), &r) in row.next.iter().zip(row.probability).zip(row.reward) {
                    let next = next as usize;
                    best += p * (r + m.gamma * q.max(next));
                    follow += p * (r + m.gamma * q.get(next, h[next]));
                }
                let (got, got_h) = (optimal.get(x, u), of_policy.get(x, u));
                prop_assert!(
                    (got - best).abs() <= 1e-10,
                    "(TQ)({x},{u}) = {got} but the definition gives {best}"
                );
                prop_assert!(
                    (got_h - follow).abs() <= 1e-10,
                    "(T^h Q)({x},{u}) = {got_h} but the definition gives {follow}"
                );
            }
        }
    }

    /// Q-iteration ends at a fixed point of `T`, and its values are those of policy iteration.
    #[test]
    fn q_iteration_reaches_the_fixed_point_of_policy_iteration(m in model()) {
        let solved = QIteration { tolerance: 1e-12, ..QIteration::default() }
            .solve(&m.mdp)
            .unwrap();
        prop_assert_eq!(solved.termination, Termination::Converged);
        let q = &solved.q;
        let fixed_point_gap = bellman_optimality(&m.mdp, q).unwrap().max_distance(q);
        prop_assert!(fixed_point_gap <= 1e-11, "‖TQ − Q‖∞ = {fixed_point_gap}");

        let pi = PolicyIteration { evaluation: EvaluationMethod::Exact, ..Default::default() }
            .solve(&m.mdp)
            .unwrap();
        prop_assert_eq!(pi.termination, Termination::Converged);
        let v_pi = pi.q.policy_values(&pi.policy);
        let v_qi = q.state_values();
        for (x, (qi, pi)) in v_qi.iter().zip(&v_pi).enumerate() {
            prop_assert!(
                (qi - pi).abs() <= 1e-8,
                "state {x}: V from Q-iteration {qi} vs policy iteration {pi}"
            );
        }
        // The greedy policy of Q-iteration's Q is as good as policy iteration's policy.
        let greedy = q.greedy_policy();
        let v_greedy = exact().solve(&FixedPolicy { mdp: &m.mdp, policy: &greedy }).unwrap().q.policy_values(&greedy);
        for (x, (g, best)) in v_greedy.iter().zip(&v_pi).enumerate() {
            prop_assert!(
                (g - best).abs() <= 1e-8,
                "state {x}: V of the greedy policy {greedy:?} is {g} but policy iteration's {:?} \
                 gives {best}",
                pi.policy
            );
        }
    }

    /// Successive policies of policy iteration never lose value in any state.
    #[test]
    fn policy_iteration_never_gets_worse((m, h0) in model_with_policy()) {
        let pi = PolicyIteration {
            evaluation: EvaluationMethod::Exact,
            record_q: true,
            initial_policy: Some(h0.clone()),
            ..Default::default()
        }
        .solve(&m.mdp)
        .unwrap();
        prop_assert_eq!(pi.termination, Termination::Converged);
        prop_assert_eq!(pi.q_history.len(), pi.policies.len());
        prop_assert_eq!(&pi.policies[0], &h0);
        let values: Vec<Vec<f64>> = pi
            .q_history
            .iter()
            .zip(&pi.policies)
            .map(|(q, h)| q.policy_values(h))
            .collect();
        for (k, pair) in values.windows(2).enumerate() {
            for (x, (before, after)) in pair[0].iter().zip(&pair[1]).enumerate() {
                prop_assert!(
                    *after >= before - 1e-9,
                    "iteration {k} → {}: V(state {x}) fell from {before} to {after} \
                     (policies {:?} → {:?})",
                    k + 1,
                    pi.policies[k],
                    pi.policies[k + 1]
                );
            }
        }
        // The recorded Q of each policy is its exact Q-function.
        for (q, h) in pi.q_history.iter().zip(&pi.policies) {
            let direct = exact().solve(&FixedPolicy { mdp: &m.mdp, policy: h }).unwrap().q;
            let scale = 1.0 + max_norm(direct.values().iter().copied());
            prop_assert!(q.max_distance(&direct) <= 1e-12 * scale);
        }
    }

    /// The linear solve and the iterative sweeps give the same `Q^h`.
    #[test]
    fn exact_and_iterative_policy_evaluation_agree((m, h) in model_with_policy()) {
        let by_solve = exact().solve(&FixedPolicy { mdp: &m.mdp, policy: &h }).unwrap();
        let by_sweeps = PolicyEvaluation {
            method: EvaluationMethod::Iterative { tolerance: 1e-12, max_sweeps: 100_000 },
            ..Default::default()
        }
        .solve(&FixedPolicy { mdp: &m.mdp, policy: &h })
        .unwrap();
        prop_assert_eq!(by_sweeps.termination, Termination::Converged);
        let bound = m.gamma / (1.0 - m.gamma) * 1e-12 + 1e-9;
        let distance = by_solve.q.max_distance(&by_sweeps.q);
        prop_assert!(distance <= bound, "‖Q_exact − Q_iterative‖∞ = {distance} > {bound}");
        // And `Q^h` is the fixed point of `T^h`.
        let gap = bellman_policy(&m.mdp, &by_solve.q, &h).unwrap().max_distance(&by_solve.q);
        prop_assert!(gap <= 1e-9, "‖T^h Q^h − Q^h‖∞ = {gap}");
    }
}

/// One way of breaking a valid table.
#[derive(Debug, Clone)]
enum Corruption {
    /// Set the probability of an entry to a negative `value`.
    NegativeProbability { entry: usize, value: f64 },
    /// Set the probability of an entry to NaN.
    NanProbability { entry: usize },
    /// Multiply every probability of a row by `factor`.
    ScaleRow { row: usize, factor: f64 },
    /// Send an entry to `states + offset`.
    NextOutOfRange { entry: usize, offset: u32 },
    /// Give an entry a NaN or infinite reward.
    NonFiniteReward { entry: usize, reward: f64 },
    /// Replace γ.
    Gamma(f64),
    /// Declare zero states.
    NoStates,
    /// Declare zero actions.
    NoActions,
    /// Remove every entry of a row and move the later offsets down.
    EmptyRow { row: usize },
    /// Drop the last row offset.
    TruncatedOffsets,
    /// One reward too many.
    ExtraReward,
}

fn corruption(rows: usize, entries: usize) -> impl Strategy<Value = Corruption> {
    let factor = prop_oneof![
        0.0f64..=0.999,
        1.001f64..=2.0,
        Just(0.0),
        Just(1.0 - 1e-8),
        Just(1.0 + 1e-8),
        Just(1.0 - 2.0 * PROBABILITY_TOLERANCE),
        Just(1.0 + 2.0 * PROBABILITY_TOLERANCE),
    ];
    let non_finite = prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)];
    // γ = 1 is a valid (undiscounted) model; just above it is not.
    let gamma = prop_oneof![
        Just(1.0 + f64::EPSILON),
        (1.0 + f64::EPSILON)..=10.0,
        Just(f64::INFINITY),
        -10.0f64..0.0,
        Just(-f64::MIN_POSITIVE),
        Just(f64::NAN),
        Just(f64::NEG_INFINITY),
    ];
    prop_oneof![
        (
            0..entries,
            prop_oneof![
                Just(5e-324f64),
                Just(f64::MIN_POSITIVE),
                Just(1e-10),
                1e-12f64..=1.0
            ],
        )
            .prop_map(|(entry, v)| Corruption::NegativeProbability { entry, value: -v }),
        (0..entries).prop_map(|entry| Corruption::NanProbability { entry }),
        (0..rows, factor).prop_map(|(row, factor)| Corruption::ScaleRow { row, factor }),
        (0..entries, prop_oneof![0u32..=5, Just(u32::MAX - 10)])
            .prop_map(|(entry, offset)| Corruption::NextOutOfRange { entry, offset }),
        (0..entries, non_finite)
            .prop_map(|(entry, reward)| Corruption::NonFiniteReward { entry, reward }),
        gamma.prop_map(Corruption::Gamma),
        Just(Corruption::NoStates),
        Just(Corruption::NoActions),
        (0..rows).prop_map(|row| Corruption::EmptyRow { row }),
        Just(Corruption::TruncatedOffsets),
        Just(Corruption::ExtraReward),
    ]
}

fn model_with_corruption() -> impl Strategy<Value = (Model, Corruption)> {
    model().prop_flat_map(|m| {
        let rows = m.states() * m.actions();
        let entries = m.table.next.len();
        (Just(m), corruption(rows, entries))
    })
}

/// The row (`state`, `action`) that holds `entry`.
fn row_of(table: &TransitionTable, entry: usize) -> (usize, usize) {
    let row = table.row_start.partition_point(|&start| start <= entry) - 1;
    (row / table.actions, row % table.actions)
}

/// What validation must report for a corruption.
#[derive(Debug)]
enum Expected {
    Exactly(ModelError),
    /// A variant whose payload holds a NaN (so `==` cannot compare it): checked by `matches`.
    Matching(&'static str, fn(&ModelError) -> bool),
}

/// Applies `corruption` to the table; returns the corrupt table, γ, what validation must
/// report and the `state s, action a` text the message must contain (if any).
fn corrupt(m: &Model, corruption: &Corruption) -> (TransitionTable, f64, Expected, Option<String>) {
    let mut t = m.table.clone();
    let mut gamma = m.gamma;
    let at = |(s, a): (usize, usize)| Some(format!("state {s}, action {a}"));
    let (expected, location) = match *corruption {
        Corruption::NegativeProbability { entry, value } => {
            t.probability[entry] = value;
            let (state, action) = row_of(&t, entry);
            (
                Expected::Exactly(ModelError::InvalidProbability {
                    state,
                    action,
                    next: t.next[entry] as usize,
                    probability: value,
                }),
                at((state, action)),
            )
        }
        Corruption::NanProbability { entry } => {
            t.probability[entry] = f64::NAN;
            let (state, action) = row_of(&t, entry);
            (
                Expected::Matching("InvalidProbability(NaN)", |e| {
                    matches!(e, ModelError::InvalidProbability { probability, .. }
                        if probability.is_nan())
                }),
                at((state, action)),
            )
        }
        Corruption::ScaleRow { row, factor } => {
            let range = t.row_start[row]..t.row_start[row + 1];
            for p in &mut t.probability[range.clone()] {
                *p *= factor;
            }
            let (state, action) = (row / t.actions, row % t.actions);
            let too_large = range
                .clone()
                .find(|&j| t.probability[j] > 1.0 + PROBABILITY_TOLERANCE);
            let expected = match too_large {
                Some(j) => ModelError::InvalidProbability {
                    state,
                    action,
                    next: t.next[j] as usize,
                    probability: t.probability[j],
                },
                None => ModelError::RowNotStochastic {
                    state,
                    action,
                    sum: t.probability[range].iter().sum(),
                    tolerance: PROBABILITY_TOLERANCE,
                },
            };
            (Expected::Exactly(expected), at((state, action)))
        }
        Corruption::NextOutOfRange { entry, offset } => {
            let next = t.states as u32 + offset;
            t.next[entry] = next;
            let (state, action) = row_of(&t, entry);
            (
                Expected::Exactly(ModelError::NextStateOutOfRange {
                    state,
                    action,
                    next: next as usize,
                    states: t.states,
                }),
                at((state, action)),
            )
        }
        Corruption::NonFiniteReward { entry, reward } => {
            t.reward[entry] = reward;
            let (state, action) = row_of(&t, entry);
            let next = t.next[entry] as usize;
            let expected = if reward.is_nan() {
                Expected::Matching(
                    "NonFiniteReward(NaN)",
                    |e| matches!(e, ModelError::NonFiniteReward { reward, .. } if reward.is_nan()),
                )
            } else {
                Expected::Exactly(ModelError::NonFiniteReward {
                    state,
                    action,
                    next,
                    reward,
                })
            };
            (expected, at((state, action)))
        }
        Corruption::Gamma(g) => {
            gamma = g;
            let expected = if g.is_nan() {
                Expected::Matching(
                    "InvalidGamma(NaN)",
                    |e| matches!(e, ModelError::InvalidGamma { gamma } if gamma.is_nan()),
                )
            } else {
                Expected::Exactly(ModelError::InvalidGamma { gamma: g })
            };
            (expected, None)
        }
        Corruption::NoStates => {
            t.states = 0;
            (Expected::Exactly(ModelError::NoStates), None)
        }
        Corruption::NoActions => {
            t.actions = 0;
            (Expected::Exactly(ModelError::NoActions), None)
        }
        Corruption::EmptyRow { row } => {
            let range = t.row_start[row]..t.row_start[row + 1];
            let removed = range.len();
            t.next.drain(range.clone());
            t.probability.drain(range.clone());
            t.reward.drain(range);
            for start in &mut t.row_start[row + 1..] {
                *start -= removed;
            }
            let (state, action) = (row / t.actions, row % t.actions);
            (
                Expected::Exactly(ModelError::EmptyRow { state, action }),
                at((state, action)),
            )
        }
        Corruption::TruncatedOffsets => {
            t.row_start.pop();
            (
                Expected::Matching("Malformed", |e| matches!(e, ModelError::Malformed(_))),
                None,
            )
        }
        Corruption::ExtraReward => {
            t.reward.push(0.0);
            (
                Expected::Matching("Malformed", |e| matches!(e, ModelError::Malformed(_))),
                None,
            )
        }
    };
    (t, gamma, expected, location)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Every corruption of a valid table is rejected with the variant that names it.
    #[test]
    fn validation_rejects_every_malformed_model((m, c) in model_with_corruption()) {
        let (table, gamma, expected, location) = corrupt(&m, &c);
        let result = std::panic::catch_unwind(|| FiniteMdp::new(table.clone(), gamma));
        let result = match result {
            Ok(result) => result,
            Err(_) => {
                return Err(TestCaseError::fail(format!("FiniteMdp::new panicked on {c:?}")));
            }
        };
        let error = match result {
            Ok(_) => return Err(TestCaseError::fail(format!("{c:?} was accepted: {table:?}"))),
            Err(Error::InvalidModel(inner)) => inner,
            Err(other) => {
                let text = format!("{c:?} gave a non-model error: {other}");
                return Err(TestCaseError::fail(text));
            }
        };
        match &expected {
            Expected::Exactly(want) => prop_assert_eq!(&error, want, "corruption {:?}", c),
            Expected::Matching(what, check) => {
                prop_assert!(check(&error), "{:?}: expected {}, got {:?}", c, what, error);
            }
        }
        let message = Error::InvalidModel(error.clone()).to_string();
        prop_assert!(message.starts_with("invalid model: "), "{}", message);
        if let Some(location) = location {
            prop_assert!(
                message.contains(&location),
                "{:?}: '{}' does not name '{}'",
                c,
                message,
                location
            );
        }
    }
}

#[test]
fn the_generator_builds_models_with_the_requested_shape() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = model();
    for _ in 0..200 {
        let m = strategy.new_tree(&mut runner).unwrap().current();
        assert!((1..=7).contains(&m.states()) && (1..=4).contains(&m.actions()));
        assert!((0.0..=0.95).contains(&m.gamma));
        for x in 0..m.states() {
            for u in 0..m.actions() {
                let row = m.mdp.row(x, u);
                assert!((1..=3).contains(&row.next.len()));
                assert!(row.probability.iter().all(|&p| p > 0.0));
                assert!(row.reward.iter().all(|r| (-10.0..=10.0).contains(r)));
                let sum: f64 = row.probability.iter().sum();
                assert!((sum - 1.0).abs() <= 1e-12);
            }
        }
    }
}

#[test]
fn a_message_names_the_row_exactly() {
    // State 2, action 1 of a 3 × 2 table sums to 0.5.
    let rows: Vec<RawRow> = (0..6).map(|r| vec![(r / 2, 1.0, 0.0)]).collect();
    let mut table = table_from_rows(3, 2, &rows);
    table.probability[5] = 0.5;
    let err = FiniteMdp::new(table, 0.9).unwrap_err();
    let message = err.to_string();
    assert!(message.contains("state 2, action 1"), "{message}");
    assert!(matches!(
        err,
        Error::InvalidModel(ModelError::RowNotStochastic {
            state: 2,
            action: 1,
            ..
        })
    ));
}
