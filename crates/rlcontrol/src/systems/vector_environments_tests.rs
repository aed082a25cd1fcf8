//! [`AnyVectorEnvironment`]: the variant each system and option builds, the constructor's
//! errors, resets by [`InitialChoice`], and copies with discrete action values stepping bit
//! for bit like the plain system driven by the corresponding values.

use super::{
    AnyVectorEnvironment, BuiltSystem, InitialChoice, SYSTEMS, SystemKind, VectorOptions,
    build_system,
};
use crate::data::VectorState;
use crate::error::Error;
use crate::mdp::{ActionList, ActionValue, DiscreteActions, Space, System, VectorEnvironment};

fn copies(spec: &str, options: &VectorOptions) -> crate::Result<AnyVectorEnvironment> {
    AnyVectorEnvironment::new(build_system(spec)?, options)
}

fn discrete(num_envs: usize) -> VectorOptions {
    VectorOptions {
        num_envs,
        discrete_actions: true,
        ..VectorOptions::default()
    }
}

/// The catalog name of the system the copies hold, and whether they take discrete action
/// values.
fn kind(v: &AnyVectorEnvironment) -> (&'static str, bool) {
    use AnyVectorEnvironment as A;
    match v {
        A::Finite(_) => ("finite", false),
        A::DcMotor(_) => ("dc-motor", false),
        A::DcMotorDiscrete(_) => ("dc-motor", true),
        A::Pendulum(_) => ("pendulum", false),
        A::PendulumDiscrete(_) => ("pendulum", true),
        A::CarOnHill(_) => ("car-on-hill", false),
        A::CarOnHillDiscrete(_) => ("car-on-hill", true),
        A::MountainCar(_) => ("mountain-car", false),
        A::MountainCarDiscrete(_) => ("mountain-car", true),
        A::CartPole(_) => ("cart-pole", false),
        A::CartPoleDiscrete(_) => ("cart-pole", true),
        A::Acrobot(_) => ("acrobot", false),
        A::AcrobotDiscrete(_) => ("acrobot", true),
        A::DoubleIntegrator(_) => ("double-integrator", false),
        A::DoubleIntegratorDiscrete(_) => ("double-integrator", true),
        A::RobotArm(_) => ("robot-arm", false),
        A::RobotArmDiscrete(_) => ("robot-arm", true),
    }
}

#[test]
fn every_system_builds_its_kind_of_copies() {
    for info in SYSTEMS {
        let plain = VectorOptions {
            num_envs: 3,
            ..VectorOptions::default()
        };
        let v = copies(info.name, &plain).unwrap();
        assert_eq!((v.len(), v.is_empty()), (3, false));
        assert_eq!(v.rewards(), [0.0; 3]);
        assert_eq!(
            (v.terminated(), v.truncated()),
            (&[false; 3][..], &[false; 3][..])
        );
        let BuiltSystem::Continuous(system) = build_system(info.name).unwrap() else {
            assert_eq!(info.kind, SystemKind::Finite);
            let mdp = v.finite().unwrap().system();
            assert!(v.is_finite());
            assert_eq!(kind(&v), ("finite", false));
            assert_eq!(v.action_count(), Some(mdp.num_actions()));
            assert_eq!(v.continuous_action_space(), None);
            assert_eq!(v.state_space(), mdp.state_space());
            assert_eq!(
                (v.gamma(), v.reward_range()),
                (mdp.gamma(), mdp.reward_range())
            );
            continue;
        };
        assert!(!v.is_finite() && v.finite().is_none());
        assert_eq!(kind(&v), (info.name, false));
        assert_eq!(v.action_count(), None);
        assert_eq!(v.gamma(), system.gamma());
        let space = v.continuous_action_space().unwrap();
        assert!(matches!(&space, Space::Box(b) if b.dimension() == system.action_dimension()));
        assert_eq!(v.state_space().dimension(), system.dimension());

        // The discrete action values: the preset's, or the ones given.
        let d = copies(info.name, &discrete(2)).unwrap();
        assert_eq!(kind(&d), (info.name, true));
        assert_eq!(d.action_count(), Some(system.preset().actions.len()));
        assert_eq!(d.continuous_action_space(), Some(space));
        assert_eq!((d.gamma(), d.state_space()), (v.gamma(), v.state_space()));
        let first = ActionList::vectors(&[system.preset().actions.get(0).to_vec()]).unwrap();
        let one = VectorOptions {
            actions: Some(first),
            ..discrete(2)
        };
        assert_eq!(copies(info.name, &one).unwrap().action_count(), Some(1));
    }
}

#[test]
fn action_values_are_the_given_or_the_presets() {
    let preset = crate::systems::DcMotor::default().preset();
    let given = ActionList::scalars(vec![-1.0, 1.0]);
    let with = VectorOptions {
        actions: Some(given.clone()),
        ..VectorOptions::default()
    };
    assert_eq!(with.action_values(Some(&preset)), Ok(given));
    assert_eq!(
        VectorOptions::default().action_values(Some(&preset)),
        Ok(preset.actions.clone())
    );
    assert_eq!(
        VectorOptions::default().action_values(None),
        Ok(ActionList::default())
    );
    assert!(matches!(
        with.action_values(None),
        Err(Error::Unsupported(_))
    ));
    // Empty values are kept, and refused only for discrete actions.
    let empty = VectorOptions {
        actions: Some(ActionList::scalars(vec![])),
        ..VectorOptions::default()
    };
    assert_eq!(copies("dc-motor", &empty).unwrap().action_count(), None);
}

#[test]
fn the_constructor_refuses_what_the_binding_refuses() {
    let message = |spec: &str, options: VectorOptions| {
        let error = copies(spec, &options).unwrap_err();
        assert!(
            matches!(error, Error::Format(_) | Error::Unsupported(_)),
            "{error:?}"
        );
        error.to_string()
    };
    let values = Some(ActionList::scalars(vec![1.0]));
    // num_envs first, then max_steps, then the values, then the discrete actions.
    let none = VectorOptions {
        num_envs: 0,
        max_steps: Some(0),
        actions: values.clone(),
        ..discrete(1)
    };
    assert_eq!(message("forest", none), "num_envs = 0; expected at least 1");
    let zero_steps = VectorOptions {
        max_steps: Some(0),
        actions: values.clone(),
        ..discrete(1)
    };
    assert_eq!(
        message("forest", zero_steps),
        "max_steps = 0; expected at least 1 or None"
    );
    let finite_values = VectorOptions {
        actions: values,
        ..discrete(1)
    };
    assert_eq!(
        message("cleaning-robot", finite_values),
        "actions applies to continuous systems (a finite system's actions are its own)"
    );
    assert_eq!(
        message("gridworld", discrete(1)),
        "discrete_actions applies to continuous systems (a finite system's actions are \
         discrete already)"
    );
    let empty = VectorOptions {
        actions: Some(ActionList::scalars(vec![])),
        ..discrete(1)
    };
    assert_eq!(
        message("pendulum", empty),
        "actions is empty; give at least one action value"
    );
    let evaluation = VectorOptions {
        initial: InitialChoice::Evaluation,
        ..VectorOptions::default()
    };
    assert!(message("forest", evaluation).contains("needs a continuous system"));
    // The values DiscreteActions refuses: outside the range, or of another dimension.
    let outside = VectorOptions {
        actions: Some(ActionList::scalars(vec![1e3])),
        ..discrete(1)
    };
    let error = copies("dc-motor", &outside).unwrap_err().to_string();
    assert!(error.contains("1000 is outside [-10, 10]"), "{error}");
    let scalar_torques = VectorOptions {
        actions: Some(ActionList::scalars(vec![1.0])),
        ..discrete(1)
    };
    let error = copies("robot-arm", &scalar_torques)
        .unwrap_err()
        .to_string();
    assert!(error.contains("actions of 2 coordinates"), "{error}");
}

#[test]
fn resets_follow_the_initial_choice() {
    let options = VectorOptions {
        num_envs: 2,
        initial: InitialChoice::Test,
        seed: 7,
        ..VectorOptions::default()
    };
    let mut motors = copies("dc-motor", &options).unwrap();
    let AnyVectorEnvironment::DcMotor(v) = &motors else {
        panic!("not a motor")
    };
    let test = v.system().test_state();
    assert_eq!(v.states(), [test, test]);
    let preset = v.system().preset();
    motors
        .reset_copy_as(1, InitialChoice::Evaluation, Some(&preset))
        .unwrap();
    let evaluation = preset.evaluation_states.clone();
    let AnyVectorEnvironment::DcMotor(v) = &motors else {
        unreachable!()
    };
    assert!(evaluation.contains(&v.states()[1].to_vec()));
    assert!(
        motors
            .reset_copy_as(0, InitialChoice::Evaluation, None)
            .is_err()
    );
    assert!(motors.reset_copy(2).is_err() && motors.seed_copy(2, 0).is_err());
    // The same seed gives the same first state from the system's own distribution.
    motors.seed_copy(0, 3).unwrap();
    motors
        .reset_copy_as(0, InitialChoice::Default, None)
        .unwrap();
    motors.seed_copy(1, 3).unwrap();
    motors
        .reset_copy_as(1, InitialChoice::Default, None)
        .unwrap();
    let AnyVectorEnvironment::DcMotor(v) = &motors else {
        unreachable!()
    };
    assert_eq!(v.states()[0], v.states()[1]);

    let mut robots = copies("cleaning-robot", &options).unwrap();
    let test = robots.finite().unwrap().system().test_state();
    robots.reset_copy(0).unwrap();
    assert_eq!(robots.finite().unwrap().states(), [test, test]);
    robots
        .reset_copy_as(1, InitialChoice::Default, None)
        .unwrap();
    let error = robots
        .reset_copy_as(1, InitialChoice::Evaluation, None)
        .unwrap_err();
    assert!(matches!(error, Error::Unsupported(_)));
}

/// The bits of the coordinates, to compare states exactly.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Steps `plain` with the values of the actions that `discrete` takes as indices, and checks
/// that states, rewards and flags agree bit for bit (also through the autoresets).
fn steps_alike<S: System>(
    plain: &mut VectorEnvironment<S>,
    discrete: &mut VectorEnvironment<DiscreteActions<S>>,
) where
    S::State: VectorState,
    S::Action: ActionValue,
{
    let values = discrete.system().actions().to_vec();
    let mut ended = 0;
    for step in 0..80 {
        let chosen: Vec<usize> = (0..plain.len())
            .map(|i| (step * 7 + i * 3) % values.len())
            .collect();
        let applied: Vec<S::Action> = chosen.iter().map(|&j| values[j].clone()).collect();
        plain.step(&applied).unwrap();
        discrete.step(&chosen).unwrap();
        for (a, b) in plain.states().iter().zip(discrete.states()) {
            assert_eq!(bits(a.as_slice()), bits(b.as_slice()), "step {step}");
        }
        assert_eq!(bits(plain.rewards()), bits(discrete.rewards()));
        assert_eq!(plain.terminated(), discrete.terminated());
        assert_eq!(plain.truncated(), discrete.truncated());
        let flags = plain.terminated().iter().zip(plain.truncated());
        ended += flags.filter(|&(&a, &b)| a || b).count();
    }
    assert!(ended > 0, "no episode ended");
}

#[test]
fn discrete_action_copies_step_like_the_plain_system_bit_for_bit() {
    use AnyVectorEnvironment as A;
    for info in SYSTEMS.iter().filter(|s| s.kind == SystemKind::Continuous) {
        let options = VectorOptions {
            num_envs: 3,
            max_steps: Some(25),
            seed: 11,
            ..VectorOptions::default()
        };
        let mut plain = copies(info.name, &options).unwrap();
        let discrete_options = VectorOptions {
            discrete_actions: true,
            ..options
        };
        let mut discrete = copies(info.name, &discrete_options).unwrap();
        match (&mut plain, &mut discrete) {
            (A::DcMotor(p), A::DcMotorDiscrete(d)) => steps_alike(p, d),
            (A::Pendulum(p), A::PendulumDiscrete(d)) => steps_alike(p, d),
            (A::CarOnHill(p), A::CarOnHillDiscrete(d)) => steps_alike(p, d),
            (A::MountainCar(p), A::MountainCarDiscrete(d)) => steps_alike(p, d),
            (A::CartPole(p), A::CartPoleDiscrete(d)) => steps_alike(p, d),
            (A::Acrobot(p), A::AcrobotDiscrete(d)) => steps_alike(p, d),
            (A::DoubleIntegrator(p), A::DoubleIntegratorDiscrete(d)) => steps_alike(p, d),
            (A::RobotArm(p), A::RobotArmDiscrete(d)) => steps_alike(p, d),
            (p, d) => panic!("{}: {:?} and {:?}", info.name, kind(p), kind(d)),
        }
    }
}

#[test]
fn the_macros_reach_every_variant() {
    let mut dimensions = Vec::new();
    for info in SYSTEMS {
        let options = match info.kind {
            SystemKind::Finite => VectorOptions::default(),
            SystemKind::Continuous => discrete(1),
        };
        for v in [
            copies(info.name, &VectorOptions::default()).unwrap(),
            copies(info.name, &options).unwrap(),
        ] {
            let by_state = crate::with_any_vector_environment!(&v,
                v => v.states()[0].as_slice().len(),
                _f => 0);
            let by_action = crate::with_vector_environment_actions!(&v,
                finite _f => 0,
                discrete d => d.system().inner().state_space().dimension(),
                continuous c => c.system().state_space().dimension());
            assert_eq!(by_state, by_action, "{}", info.name);
            dimensions.push(by_state);
        }
    }
    assert!(dimensions.contains(&4) && dimensions.contains(&0));
}

#[test]
fn more_copies_than_the_memory_holds_are_refused_by_name_before_allocating() {
    for spec in ["forest", "dc-motor"] {
        let options = VectorOptions {
            num_envs: 1 << 60,
            ..VectorOptions::default()
        };
        let error = copies(spec, &options).unwrap_err();
        assert!(matches!(error, Error::TooLarge { .. }), "{error:?}");
        let message = error.to_string();
        assert!(
            message.starts_with(&format!("num_envs = {} is too large", 1usize << 60)),
            "{message}"
        );
    }
}
