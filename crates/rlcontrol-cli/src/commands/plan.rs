//! `rlcontrol plan`: optimistic planning as an online controller.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use rlcontrol::Solver;
use rlcontrol::data::VectorState;
use rlcontrol::dp::{
    ClosedLoop, FINITE_CLOSED_LOOP_STEPS, Lookahead, OptimisticPlanning, PlannedStep,
    PlannedTrajectory, RootValues, StochasticPlanning,
};
use rlcontrol::mdp::FiniteMdp;
use rlcontrol::mdp::{ActionValue, DiscreteActions, System};
use rlcontrol::systems::{BuiltSystem, ContinuousPreset};
use rlcontrol_plot::{TimeSeries, angle_panels, write_time_series};
use serde_json::{Value, json};

use crate::format::{Table, action_json, number};
use crate::progress::Bar;
use crate::target::any_system;

/// Options of `plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A built-in system or model file: deterministic ones (`cleaning-robot`, `gridworld`,
    /// `dc-motor`, `pendulum`, `car-on-hill`, ...) by optimistic planning (Alg. 3.6), stochastic
    /// finite ones (`stochastic-cleaning-robot`, ...) by stochastic optimistic planning.
    pub system: String,
    /// Expansions n of the look-ahead tree per step.
    #[arg(long, default_value_t = 50, value_parser = crate::numbers::count)]
    pub expansions: usize,
    /// Steps to control (default: 100 for finite systems, 160 = 0.8 s for the DC motor,
    /// 600 = 3 s for the pendulum, 100 = 10 s for the car). Stops earlier at a terminal state.
    #[arg(long, value_parser = crate::numbers::whole)]
    pub steps: Option<usize>,
    /// Discrete actions of a continuous system (default -10,0,10 V for the DC motor,
    /// -3,0,3 V for the pendulum, -4,4 for the car on the hill); for the robot arm each
    /// action is its two torques joined by ':' (-1.5:-1,0:0,1.5:1).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_name = "U,U,..."
    )]
    pub actions: Option<Vec<crate::actions::ActionArg>>,
    /// Initial state: a state index for finite systems, the comma-separated coordinates for
    /// continuous ones (default: the system's test state, e.g. -3.14159,0 for the DC motor).
    #[arg(long, allow_hyphen_values = true, value_name = "X")]
    pub initial: Option<String>,
    /// Steps each action is held, in the look-ahead tree and when applied (1: Alg. 3.6;
    /// more gives slow systems such as the pendulum a longer look-ahead).
    #[arg(long, default_value_t = 1, value_parser = crate::numbers::count)]
    pub hold: usize,
    /// Also plot the trajectory (states, action and reward against time): a .svg or .png file,
    /// or a directory that receives trajectory.svg and trajectory.png.
    #[arg(long, value_name = "DIR|FILE")]
    pub plot: Option<std::path::PathBuf>,
    /// Replace plot files left by an earlier run (they are never replaced otherwise).
    #[arg(long, requires = "plot")]
    pub overwrite: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// The tree on a stochastic finite model: closed-loop (OP-MDP, Buşoniu & Munos 2012) or
    /// open-loop (action sequences under their exact state distributions).
    #[arg(
        long,
        default_value = "closed-loop",
        value_name = "closed-loop|open-loop"
    )]
    pub lookahead: String,
    /// Seed of the generator that draws a stochastic model's successors in the closed loop.
    #[arg(long, default_value_t = 0, value_parser = crate::numbers::seed)]
    pub seed: u64,
}

/// How states are shown: as text, as JSON, and as numbers for the trajectory plot.
struct StateView<'a, X> {
    text: &'a dyn Fn(&X) -> String,
    json: &'a dyn Fn(&X) -> Value,
    /// Plot panel names of the state components, and the components.
    panels: &'a [&'a str],
    components: &'a dyn Fn(&X) -> Vec<f64>,
    /// Time between steps (s), or 1 for finite systems (the axis is then the step).
    sampling_time: f64,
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
            let view = StateView {
                text: &|x: &usize| mdp.state_name(*x),
                json: &|x: &usize| json!(x),
                panels: &["state"],
                components: &|x: &usize| vec![*x as f64],
                sampling_time: 1.0,
            };
            let steps = args.steps.unwrap_or(FINITE_CLOSED_LOOP_STEPS);
            if mdp.is_deterministic() {
                plan(args, &name, &mdp, initial, steps, &labels, &view)
            } else {
                plan_stochastic(args, &name, &mdp, initial, steps, &labels, &view)
            }
        }
        BuiltSystem::Continuous(system) => {
            let name = system.name();
            rlcontrol::with_continuous_system!(system, system => {
                let preset = system.preset();
                let actions = match &args.actions {
                    Some(given) => crate::actions::action_list(given)?,
                    None => preset.planning_actions.clone(),
                };
                continuous(args, name, DiscreteActions::from_list(system, &actions)?, &preset)
            })
        }
    }
}

fn continuous<S>(
    args: &PlanArgs,
    name: &str,
    system: DiscreteActions<S>,
    preset: &ContinuousPreset,
) -> Result<ExitCode>
where
    S: System,
    S::Action: ActionValue,
    S::State: VectorState,
{
    let dimension = preset.state_labels.len();
    let initial = match &args.initial {
        Some(text) => {
            let values: Vec<f64> = text
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    anyhow::anyhow!(
                        "--initial {text}: expected {} comma-separated numbers ({})",
                        dimension,
                        preset.state_labels.join(", ")
                    )
                })?;
            if values.len() != dimension {
                bail!(
                    "--initial {text}: {name} has {dimension} state coordinates ({}), not {}",
                    preset.state_labels.join(", "),
                    values.len()
                );
            }
            if values.iter().any(|v| !v.is_finite()) {
                bail!("--initial {text}: the state must be finite");
            }
            S::State::from_slice(&values)
        }
        None => system.test_state(),
    };
    let labels: Vec<Value> = system
        .action_list()
        .iter()
        .map(|u| match u {
            [value] => json!(value),
            values => json!(values),
        })
        .collect();
    let view = StateView {
        text: &|x: &S::State| {
            let parts: Vec<String> = x.as_slice().iter().map(|&v| number(v)).collect();
            format!("({})", parts.join(", "))
        },
        json: &|x: &S::State| json!(x.as_slice()),
        panels: &preset.state_labels,
        components: &|x: &S::State| x.as_slice().to_vec(),
        sampling_time: preset.sampling_time,
    };
    let steps = args.steps.unwrap_or(preset.test_steps);
    plan(args, name, &system, initial, steps, &labels, &view)
}

fn plan<S: System<Action = usize>>(
    args: &PlanArgs,
    name: &str,
    system: &S,
    initial: S::State,
    steps: usize,
    labels: &[Value],
    view: &StateView<S::State>,
) -> Result<ExitCode> {
    let planner = OptimisticPlanning {
        expansions: args.expansions,
        hold: args.hold,
    };
    let (plots, start, mut bar) = prepare(args, steps)?;
    let run = planner.solve_observed(
        &ClosedLoop {
            system,
            initial,
            steps,
        },
        &mut bar,
    )?;
    bar.finish();
    report(
        args,
        name,
        system.gamma(),
        ("optimistic-planning", "optimistic planning"),
        &run,
        labels,
        view,
        &plots,
        start,
    )
}

/// The plot files (checked before the work starts), the start time and the progress bar of a
/// run of `steps` steps.
fn prepare(args: &PlanArgs, steps: usize) -> Result<(Vec<std::path::PathBuf>, Instant, Bar)> {
    let plots = match &args.plot {
        Some(path) => crate::format::plot_files(path, "trajectory", args.overwrite)?,
        None => Vec::new(),
    };
    let bar = Bar::per_step(steps as u64, "planning")
        .with_hint("fewer --expansions or --steps make it shorter");
    Ok((plots, Instant::now(), bar))
}

/// Stochastic optimistic planning (OP-MDP, or open loop with `--lookahead open-loop`) on a
/// stochastic finite model, the successors drawn from the model with `--seed`.
fn plan_stochastic(
    args: &PlanArgs,
    name: &str,
    mdp: &FiniteMdp,
    initial: usize,
    steps: usize,
    labels: &[Value],
    view: &StateView<usize>,
) -> Result<ExitCode> {
    if args.hold != 1 {
        bail!("--hold applies to deterministic systems; {name} is stochastic");
    }
    let lookahead = match args.lookahead.as_str() {
        "closed-loop" => Lookahead::ClosedLoop,
        "open-loop" => Lookahead::OpenLoop,
        other => bail!("--lookahead {other}: expected closed-loop or open-loop"),
    };
    let planner = StochasticPlanning {
        expansions: args.expansions,
        lookahead,
        seed: args.seed,
    };
    let (plots, start, mut bar) = prepare(args, steps)?;
    let run = planner.solve_observed(
        &ClosedLoop {
            system: mdp,
            initial,
            steps,
        },
        &mut bar,
    )?;
    bar.finish();
    let algorithm = match lookahead {
        Lookahead::ClosedLoop => (
            "stochastic-optimistic-planning",
            "stochastic optimistic planning (closed loop, OP-MDP)",
        ),
        Lookahead::OpenLoop => (
            "stochastic-optimistic-planning",
            "stochastic optimistic planning (open loop)",
        ),
    };
    report(
        args,
        name,
        mdp.gamma(),
        algorithm,
        &run,
        labels,
        view,
        &plots,
        start,
    )
}

/// Prints (or writes as JSON and plots) a receding-horizon run.
#[allow(clippy::too_many_arguments)]
fn report<X, D: RootValues>(
    args: &PlanArgs,
    name: &str,
    gamma: f64,
    (algorithm, title): (&str, &str),
    run: &PlannedTrajectory<X, D>,
    labels: &[Value],
    view: &StateView<X>,
    plots: &[std::path::PathBuf],
    start: Instant,
) -> Result<ExitCode> {
    let (show_state, state_json) = (view.text, view.json);
    let (trajectory, terminated, evaluations, state) = (
        &run.steps,
        run.terminated,
        run.evaluations,
        &run.final_state,
    );
    let seconds = start.elapsed().as_secs_f64();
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
    for file in plots {
        write_time_series(&trajectory_plot(name, trajectory, labels, view), file)?;
    }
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
                    "q_lower_bounds": s.decision.root_values(),
                })
            })
            .collect();
        let out = json!({
            "system": name,
            "algorithm": algorithm,
            "lookahead": (algorithm != "optimistic-planning").then_some(&args.lookahead),
            "expansions": args.expansions,
            "gamma": gamma,
            "actions": labels,
            "trajectory": steps_json,
            "final_state": state_json(state),
            "steps": trajectory.len(),
            "terminated": terminated,
            "termination": run.termination,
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
        "{title} on {name}: actions {{{}}}, n = {} expansions per step, gamma = {gamma}",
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
        show_state(state),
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

/// The trajectory as stacked panels: each state component, the action value (one panel per
/// input) and the reward.
fn trajectory_plot<X, D>(
    name: &str,
    trajectory: &[PlannedStep<X, D>],
    labels: &[Value],
    view: &StateView<X>,
) -> TimeSeries {
    let time: Vec<f64> = (0..trajectory.len())
        .map(|k| k as f64 * view.sampling_time)
        .collect();
    let components: Vec<Vec<f64>> = trajectory
        .iter()
        .map(|s| (view.components)(&s.state))
        .collect();
    let mut panels: Vec<(String, Vec<f64>)> = view
        .panels
        .iter()
        .enumerate()
        .map(|(i, panel)| (panel.to_string(), components.iter().map(|c| c[i]).collect()))
        .collect();
    // An action's value: a number, one number per input (the arm's torques), or else its
    // index (a finite model's named actions).
    let inputs = labels.first().and_then(Value::as_array).map_or(1, Vec::len);
    let value = |u: usize, i: usize| match &labels[u] {
        Value::Array(values) => values.get(i).and_then(Value::as_f64),
        other => other.as_f64(),
    };
    for i in 0..inputs {
        let label = rlcontrol::mdp::ActionList::input_label(i, inputs);
        let values = trajectory
            .iter()
            .map(|s| value(s.action, i).unwrap_or(s.action as f64))
            .collect();
        panels.push((label, values));
    }
    panels.push(("r".into(), trajectory.iter().map(|s| s.reward).collect()));
    TimeSeries {
        angles: angle_panels(&panels),
        title: format!("optimistic planning on {name}"),
        time,
        time_label: if view.sampling_time == 1.0 {
            "step".into()
        } else {
            "t (s)".into()
        },
        panels,
    }
}
