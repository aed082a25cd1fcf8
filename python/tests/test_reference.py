"""The lecture notes' results on the cleaning robot, through the Python API (Table 3.1 and
the costs of §3)."""

import numpy as np

import rlcontrol

LEFT, RIGHT = 0, 1

# Table 3.1: Q_1 … Q_5, rows x = 0 … 5, columns Q(x, −1), Q(x, +1).
TABLE_3_1 = np.array(
    [
        [[0, 0], [1, 0], [0, 0], [0, 0], [0, 5], [0, 0]],
        [[0, 0], [1, 0], [0.5, 0], [0, 2.5], [0, 5], [0, 0]],
        [[0, 0], [1, 0.25], [0.5, 1.25], [0.25, 2.5], [1.25, 5], [0, 0]],
        [[0, 0], [1, 0.625], [0.5, 1.25], [0.625, 2.5], [1.25, 5], [0, 0]],
        [[0, 0], [1, 0.625], [0.5, 1.25], [0.625, 2.5], [1.25, 5], [0, 0]],
    ]
)


def test_q_iteration_iterates_are_table_3_1(robot):
    result = rlcontrol.QIteration(tolerance=0.0, record_iterates=True).solve(robot)
    assert result.iterations == 5
    assert result.evaluations == 240
    assert result.termination == "converged"
    assert result.iterates.shape == (5, 6, 2)
    np.testing.assert_array_equal(result.iterates, TABLE_3_1)
    # Q_4 = Q_5 = Q*.
    np.testing.assert_array_equal(result.iterates[3], result.q)
    np.testing.assert_array_equal(result.residuals, [5.0, 2.5, 1.25, 0.375, 0.0])
    np.testing.assert_array_equal(result.v, [0.0, 1.0, 1.25, 2.5, 5.0, 0.0])
    assert result.policy.dtype == np.int64
    assert list(result.policy[1:5]) == [LEFT, RIGHT, RIGHT, RIGHT]
    assert result.error_bound == 0.0


def test_q_iteration_with_the_default_tolerance_costs_240(robot):
    result = rlcontrol.QIteration().solve(robot)
    assert (result.iterations, result.evaluations) == (5, 240)
    assert result.iterates.shape == (0, 6, 2)


def test_policy_iteration_sweeps_and_cost(robot):
    solver = rlcontrol.PolicyIteration(
        evaluation="iterative",
        evaluation_tolerance=0.0,
        max_sweeps=1000,
        initial_policy=[LEFT] * 6,
        record_q=True,
    )
    result = solver.solve(robot)
    assert list(result.evaluation_sweeps) == [6, 5, 4, 5]
    assert result.evaluations == 1008
    assert result.iterations == 4
    assert result.termination == "converged"
    np.testing.assert_array_equal(
        result.policies[:, 1:5],
        [
            [LEFT, LEFT, LEFT, LEFT],
            [LEFT, LEFT, LEFT, RIGHT],
            [LEFT, LEFT, RIGHT, RIGHT],
            [LEFT, RIGHT, RIGHT, RIGHT],
        ],
    )
    np.testing.assert_array_equal(
        result.q_history[0], [[0, 0], [1, 0.25], [0.5, 0.125], [0.25, 0.0625], [0.125, 5], [0, 0]]
    )
    np.testing.assert_array_equal(result.q, rlcontrol.QIteration().solve(robot).q)
    assert list(result.policy) == [0, 0, 1, 1, 1, 0]


def test_exact_policy_iteration_reaches_the_same_policy(robot):
    result = rlcontrol.PolicyIteration(evaluation="exact").solve(robot)
    assert list(result.evaluation_sweeps) == [0] * result.iterations
    assert list(result.policy[1:5]) == [LEFT, RIGHT, RIGHT, RIGHT]


def test_policy_search_horizon_and_cost(robot):
    result = rlcontrol.PolicySearch(accuracy=0.01).solve(robot)
    assert result.horizon == 10
    assert result.evaluations == 11520
    assert result.policies == 2**6
    assert list(result.policy[1:5]) == [LEFT, RIGHT, RIGHT, RIGHT]
    np.testing.assert_array_equal(result.v, result.returns)


def test_policy_evaluation_of_always_left(robot):
    exact = rlcontrol.PolicyEvaluation(method="exact").solve(robot, [LEFT] * 6)
    np.testing.assert_array_equal(exact.q[4], [0.125, 5.0])
    assert exact.iterations == 0
    iterative = rlcontrol.PolicyEvaluation(tolerance=0.0).solve(robot, np.zeros(6, dtype=np.int32))
    np.testing.assert_array_equal(iterative.q, exact.q)
    assert iterative.iterations == 6


def test_optimistic_planning_drives_the_robot_to_the_big_reward(robot):
    planner = rlcontrol.OptimisticPlanning(expansions=20)
    assert planner.decide(robot, 2).action == RIGHT
    assert planner.decide(robot, 1).action == LEFT
    run = planner.control(robot, 2, 10)
    assert list(run.states) == [2, 3, 4]
    assert (run.final_state, run.terminated, run.termination) == (5, True, "converged")
    assert run.discounted_return == 1.25


def test_optimistic_planning_on_the_dc_motor():
    motor = rlcontrol.systems.build("dc-motor")
    planner = rlcontrol.OptimisticPlanning(expansions=30)
    decision = planner.decide(motor, [-np.pi, 0.0])
    # From −π the motor accelerates towards 0: the largest voltage.
    assert decision.action == 2
    run = planner.control(motor, steps=40, actions=[-10.0, 0.0, 10.0])
    assert run.states.shape == (40, 2) and run.values.shape == (40, 3)
    assert abs(run.final_state[0]) < abs(run.states[0, 0])
