//! `rlcontrol plan`: optimistic planning as an online controller.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use rlcontrol::dp::{OptimisticPlanning, PlannedStep};
use rlcontrol::mdp::{DiscreteActions, System};
use rlcontrol::systems::BuiltSystem;
use serde_json::{Value, json};

use crate::format::{Table, action_json, number};
use crate::progress::step_bar;
use crate::target::any_system;

/// Options of `plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A deterministic built-in system: `cleaning-robot`, `gridworld`, `dc-motor`, `pendulum`.
    pub system: String,
    /// Expansions n of the look-ahead tree per step.
    #[arg(long, default_value_t = 50)]
    pub expansions: usize,
    /// Steps to control (default: 100 for finite systems, 160 = 0.8 s for the DC motor,
    /// 600 = 3 s for the pendulum). Stops earlier at a terminal state.
    #[arg(long)]
    pub steps: Option<usize>,
    /// Discrete actions of a continuous system (default -10,0,10 V for the DC motor and
    /// -3,0,3 V for the pendulum).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "U,U,..."
    )]
    pub actions: Option<Vec<f64>>,
    /// Initial state: a state index for finite systems, `angle,velocity` for continuous ones
    /// (default: the system's test state, e.g. -3.14159,0).
    #[arg(long, allow_hyphen_values = true, value_name = "X")]
    pub initial: Option<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PlanArgs) -> Result<ExitCode> {
    match any_system(&args.system)? {
        BuiltSystem::Finite(name, mdp) => {
            if args.actions.is_some() {
                bail!("--actions applies to continuous systems; {name} has its own finite actions");
            }
            let initial = match &args.initial {
                Some(text) => {
                    let x: usize = text.trim().parse().map_err(|_| {
                        anyhow::anyhow!("--initial {text}: expected a state index of {name}")
                    })?;
                    if x >= mdp.num_states() {
                        bail!("--initial {x}: {name} has {} states", mdp.num_states());
                    }
                    x
                }
                None => mdp.test_state(),
            };
            let labels: Vec<Value> = (0..mdp.num_actions())
                .map(|u| action_json(&mdp, u))
                .collect();
            let show_state = |x: &usize| mdp.state_name(*x);
            let state_json = |x: &usize| json!(x);
            plan(
                args,
                &name,
                &mdp,
                initial,
                args.steps.unwrap_or(100),
                &labels,
                &show_state,
                &state_json,
            )
        }
        BuiltSystem::DcMotor(motor) => {
            let voltages = args
                .actions
                .clone()
                .unwrap_or_else(|| vec![-10.0, 0.0, 10.0]);
            continuous(
                args,
                "dc-motor",
                DiscreteActions::new(motor, voltages)?,
                160,
            )
        }
        BuiltSystem::Pendulum(pendulum) => {
            let voltages = args.actions.clone().unwrap_or_else(|| vec![-3.0, 0.0, 3.0]);
            continuous(
                args,
                "pendulum",
                DiscreteActions::new(pendulum, voltages)?,
                600,
            )
        }
    }
}

fn continuous<S>(
    args: &PlanArgs,
    name: &str,
    system: DiscreteActions<S>,
    default_steps: usize,
) -> Result<ExitCode>
where
    S: System<State = [f64; 2], Action = f64>,
{
    let initial = match &args.initial {
        Some(text) => {
            let values: Vec<f64> = text
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| anyhow::anyhow!("--initial {text}: expected angle,velocity"))?;
            let [angle, velocity] = values[..] else {
                bail!("--initial {text}: expected two numbers, angle,velocity");
            };
            if !(angle.is_finite() && velocity.is_finite()) {
                bail!("--initial {text}: the state must be finite");
            }
            [angle, velocity]
        }
        None => system.test_state(),
    };
    if let Some(bad) = system.actions().iter().find(|u| !u.is_finite()) {
        bail!("--actions: {bad} is not a finite voltage");
    }
    let labels: Vec<Value> = system.actions().iter().map(|u| json!(u)).collect();
    let show_state = |x: &[f64; 2]| format!("({}, {})", number(x[0]), number(x[1]));
    let state_json = |x: &[f64; 2]| json!(x);
    plan(
        args,
        name,
        &system,
        initial,
        args.steps.unwrap_or(default_steps),
        &labels,
        &show_state,
        &state_json,
    )
}

#[allow(clippy::too_many_arguments)]
fn plan<S: System<Action = usize>>(
    args: &PlanArgs,
    name: &str,
    system: &S,
    initial: S::State,
    steps: usize,
    labels: &[Value],
    show_state: &dyn Fn(&S::State) -> String,
    state_json: &dyn Fn(&S::State) -> Value,
) -> Result<ExitCode> {
    let planner = OptimisticPlanning {
        expansions: args.expansions,
    };
    let start = Instant::now();
    // Plan step by step so the progress bar can follow; the planner itself is stateless.
    let bar = step_bar(steps as u64, "planning");
    let mut trajectory: Vec<PlannedStep<S::State>> = Vec::with_capacity(steps);
    let mut state = initial;
    let mut terminated = system.is_terminal(&state);
    let mut evaluations = 0;
    while trajectory.len() < steps && !terminated {
        let one = planner.control(system, state.clone(), 1)?;
        evaluations += one.evaluations;
        terminated = one.terminated;
        state = one.final_state;
        trajectory.extend(one.steps);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let gamma = system.gamma();
    let rewards: Vec<f64> = trajectory.iter().map(|s| s.reward).collect();
    let discounted = rlcontrol::eval::discounted_return(&rewards, gamma);
    let total: f64 = rewards.iter().sum();
    let label_text = |u: usize| match &labels[u] {
        Value::Number(n) => {
            let v = n.as_f64().unwrap_or(0.0);
            if v > 0.0 {
                format!("+{}", number(v))
            } else {
                number(v)
            }
        }
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if args.json {
        let steps_json: Vec<Value> = trajectory
            .iter()
            .enumerate()
            .map(|(k, s)| {
                json!({
                    "step": k,
                    "state": state_json(&s.state),
                    "action": labels[s.action],
                    "action_index": s.action,
                    "reward": s.reward,
                    "q_lower_bounds": s.decision.values,
                })
            })
            .collect();
        let out = json!({
            "system": name,
            "algorithm": "optimistic-planning",
            "expansions": args.expansions,
            "gamma": gamma,
            "actions": labels,
            "trajectory": steps_json,
            "final_state": state_json(&state),
            "steps": trajectory.len(),
            "terminated": terminated,
            "discounted_return": discounted,
            "return": total,
            "evaluations": evaluations,
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string(&out)?);
        return Ok(ExitCode::SUCCESS);
    }
    let actions: Vec<String> = (0..labels.len()).map(label_text).collect();
    println!(
        "optimistic planning on {name}: actions {{{}}}, n = {} expansions per step, gamma = {gamma}",
        actions.join(", "),
        args.expansions
    );
    let mut table = Table::new(vec![
        "step".into(),
        "state".into(),
        "action".into(),
        "reward".into(),
    ]);
    for (k, s) in trajectory.iter().enumerate() {
        table.row(vec![
            k.to_string(),
            show_state(&s.state),
            label_text(s.action),
            number(s.reward),
        ]);
    }
    print!("{}", table.render());
    println!(
        "final state {}{}",
        show_state(&state),
        if terminated { " (terminal)" } else { "" }
    );
    println!(
        "discounted return {} over {} steps (sum of rewards {}); cost {} evaluations; {seconds:.3} s",
        number(discounted),
        trajectory.len(),
        number(total),
        evaluations
    );
    Ok(ExitCode::SUCCESS)
}
