//! The online variants against the learners they reduce to: approximate SARSA(λ) with λ = 0
//! is approximate SARSA (Alg. 9.2), run for run and bit for bit; actor-critic with traces of
//! λ = 0 is plain actor-critic (Alg. 9.3).

use rlcontrol::experiment::Experiment;
use rlcontrol::observe::NoObserver;

fn runs(algorithm: &str) -> rlcontrol::experiment::ControlResult {
    crate::support::online_dc_motor(algorithm, 20)
}

#[test]
fn approximate_sarsa_lambda_with_lambda_zero_is_approximate_sarsa() {
    let sarsa = runs("kind = \"approx-sarsa\"");
    let zero = runs("kind = \"approx-sarsa-lambda\"\nlambda = 0.0");
    for (a, b) in sarsa.runs.iter().zip(&zero.runs) {
        assert_eq!(a.greedy_return.len(), 20);
        for (x, y) in a.greedy_return.iter().zip(&b.greedy_return) {
            assert_eq!(x.to_bits(), y.to_bits(), "{x} vs {y}");
        }
        assert_eq!(a.steps, b.steps);
    }
    // With λ > 0 the traces change what is learned.
    let traced = runs("kind = \"approx-sarsa-lambda\"\nlambda = 0.9");
    assert_ne!(traced.runs[0].greedy_return, sarsa.runs[0].greedy_return);
}

fn actor_critic(lambda: &str) -> rlcontrol::experiment::ControlResult {
    let text = format!(
        r#"
        runs = 2
        system = "dc-motor"
        trials = 15
        max_steps = 100
        evaluation_steps = 100
        seed = 9
        reference = {{ kind = "return", value = -450.0 }}
        [algorithm]
        kind = "actor-critic"
        alpha_actor = {{ kind = "constant", value = 0.01 }}
        alpha_critic = {{ kind = "constant", value = 0.2 }}
        sigma = {{ kind = "constant", value = 1.0 }}
        action_low = -10.0
        action_high = 10.0
        {lambda}
        [approximator]
        kind = "rbf"
        centres = [5, 5]
    "#
    );
    crate::support::control(&text)
}

#[test]
fn actor_critic_with_zero_lambda_traces_is_plain_actor_critic() {
    let plain = actor_critic("");
    let zero = actor_critic("lambda = 0.0");
    for (a, b) in plain.runs.iter().zip(&zero.runs) {
        assert_eq!(a.greedy_return.len(), 15);
        for (x, y) in a.greedy_return.iter().zip(&b.greedy_return) {
            // The same updates, the actor's product taken in another order: equal to rounding.
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{x} vs {y}");
        }
    }
    let traced = actor_critic("lambda = 0.8");
    assert_ne!(traced.runs[0].greedy_return, plain.runs[0].greedy_return);
    let bad = Experiment::from_toml(
        "runs = 1\ntrials = 1\nmax_steps = 10\nsystem = \"dc-motor\"\n[algorithm]\nkind = \"actor-critic\"\naction_low = -10.0\naction_high = 10.0\nlambda = 1.5\n[approximator]\nkind = \"rbf\"\ncentres = [3, 3]",
    )
    .and_then(|e| e.run(&mut NoObserver).map(|_| ()));
    let message = bad.unwrap_err().to_string();
    assert!(message.contains("lambda = 1.5"), "{message}");
}
