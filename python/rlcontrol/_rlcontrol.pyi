"""Type stubs of ``rlcontrol._rlcontrol``, the compiled part of rlcontrol (re-exported by
``rlcontrol``)."""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
"""The version of the package (the Rust crates' version)."""

_Path = Union[str, "os.PathLike[str]"]
_Observer = Optional[Callable[[int, float], Optional[bool]]]
_Parallelism = Literal["rayon", "sequential"]
_Termination = Literal["converged", "iteration-limit", "oscillating", "diverged", "stopped"]
_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

class Error(Exception):
    """The base class of every error that rlcontrol raises."""

class InvalidInputError(Error, ValueError):
    """A bad argument: an invalid model or setting, an unknown name, malformed file content,
    or arrays whose shapes do not fit."""

class SingularError(Error):
    """A linear system (exact policy evaluation) could not be solved."""

class FileError(Error, OSError):
    """The operating system refused an operation on a file (the message names it)."""

@final
class FiniteMdp:
    """A finite MDP of the library: a sparse table of transitions ``(s, a, s', P, R)``, a
    discount factor, terminal states and optional state and action names.

    Build one with :meth:`from_arrays` (MDPToolbox's layouts), :meth:`read` (the library's
    ``.npz`` and JSON files) or ``rlcontrol.systems.build("forest:states=10")``. Models
    compare by contents with ``==`` and pickle.
    """

    @staticmethod
    def from_arrays(
        P: Any,
        R: Any,
        gamma: float,
        terminal: Optional[Sequence[int]] = None,
        state_names: Optional[Sequence[str]] = None,
        action_names: Optional[Sequence[Union[str, float]]] = None,
    ) -> "FiniteMdp":
        """A model from MDPToolbox-layout arrays, read in place (no copy of dense arrays).

        ``P``: a dense ``(A, S, S)`` array, or a list (tuple, object array) of ``A``
        ``(S, S)`` matrices, each dense or a SciPy sparse matrix (read through its CSR
        arrays, never densified). ``R``: ``(S, A)``, ``(S,)`` or ``(A, S, S)`` dense, or a
        list of ``A`` ``(S, S)`` dense or sparse matrices; the expected reward of ``(s, a)``
        is ``Σ_t P[a][s, t] R[a][s, t]``. Arrays may be float64, float32 (rows renormalized
        within 1e-5) or integer, of any layout. ``terminal``: indices of absorbing
        zero-reward states. Raises :class:`InvalidInputError` naming the first problem (a row
        that does not sum to 1 with its state and action, a shape that does not fit, a NaN).
        """
    @staticmethod
    def read(path: _Path, gamma: Optional[float] = None) -> "FiniteMdp":
        """Reads a ``.npz`` (MDPToolbox layout) or ``.json`` (sparse) model file; ``gamma``
        overrides the file's discount factor."""
    def write(self, path: _Path) -> None:
        """Writes the model to a ``.npz`` or ``.json`` file (by extension), atomically; an
        existing file is not overwritten (:class:`FileError`)."""
    def with_gamma(self, gamma: float) -> "FiniteMdp":
        """The same model with discount factor ``gamma``."""
    @property
    def num_states(self) -> int:
        """Number of states ``S``."""
    @property
    def num_actions(self) -> int:
        """Number of actions ``A``."""
    @property
    def num_transitions(self) -> int:
        """Number of stored transitions of positive probability."""
    @property
    def gamma(self) -> float:
        """The discount factor ``γ``."""
    @property
    def is_deterministic(self) -> bool:
        """Whether every state-action pair has a single successor."""
    @property
    def name(self) -> Optional[str]:
        """The name of the built-in system the model came from, or None."""
    @property
    def P(self) -> _F64:
        """The transition probabilities as a new dense float64 array ``(A, S, S)``."""
    @property
    def R(self) -> _F64:
        """The expected rewards ``R[s, a]`` as a new float64 array ``(S, A)``."""
    @property
    def terminal(self) -> _I64:
        """The indices of the terminal states."""
    @property
    def initial_states(self) -> _I64:
        """The indices of the states episodes start in."""
    @property
    def state_names(self) -> Optional[List[str]]:
        """The state names, or None."""
    @property
    def action_names(self) -> Optional[List[str]]:
        """The action names as shown (``'wait'``, ``'-1'``, ``'+1'``), or None."""
    def __eq__(self, value: object, /) -> bool:
        """Whether ``other`` is a model with the same table, discount, states and names."""

@final
class System:
    """A continuous-state built-in system (the DC motor, the pendulum swing-up), as
    ``rlcontrol.systems.build`` returns it. Pickles (by its specification)."""

    @property
    def name(self) -> str:
        """The name of the built-in system (``'dc-motor'``, ``'pendulum'``)."""
    @property
    def spec(self) -> str:
        """The specification it was built from (``'pendulum:gamma=0.95'``)."""
    @property
    def gamma(self) -> float:
        """The discount factor ``γ``."""
    @property
    def state_bounds(self) -> Tuple[_F64, _F64]:
        """The state box as ``(low, high)``."""
    @property
    def test_state(self) -> _F64:
        """The standard test state of the literature, ``[angle, velocity]``."""
    @property
    def actions(self) -> List[float]:
        """The discrete actions (voltages) of the library's Q-based methods."""
    @property
    def sampling_time(self) -> float:
        """The sampling time ``Ts`` in seconds."""
    def __eq__(self, value: object, /) -> bool:
        """Whether ``other`` is the same system with the same parameters."""

class _Settings:
    """What every settings class has: attributes for its keywords, ``to_dict``,
    ``replace``, ``repr``, ``==``, ``hash`` and pickling."""

    def to_dict(self) -> Dict[str, Any]:
        """The settings as a dict of keywords (what the constructor accepts)."""
    def replace(self, **changes: Any) -> "_Settings":
        """A copy with the given settings changed (checked like the constructor's)."""
    def __getattr__(self, name: str) -> Any:
        """The value of setting ``name``."""

class _Result:
    """What every result class has: read-only fields, ``to_dict``, ``repr``, ``==`` (arrays
    compared element by element) and pickling."""

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a dict (arrays as they are)."""

@final
class QIterationResult(_Result):
    """What :meth:`QIteration.solve` returns."""

    q: _F64
    """``Q_L``, ``(S, A)``."""
    v: _F64
    """``V(x) = max_u Q(x, u)``, ``(S,)``."""
    policy: _I64
    """The greedy policy (ties to the first action), ``(S,)``."""
    iterations: int
    """Number of iterations ``L``."""
    residuals: _F64
    """``‖Q_ℓ − Q_{ℓ−1}‖∞`` for ``ℓ = 1 … L``."""
    error_bound: float
    """The guaranteed distance to the optimum, ``γ/(1−γ) ‖Q_L − Q_{L−1}‖∞``."""
    evaluations: int
    """The notes' cost: ``L |X||U| (2+|U|)`` function evaluations."""
    termination: _Termination
    """How the run ended: ``converged``, ``iteration-limit`` or ``stopped``."""
    iterates: _F64
    """``Q_1 … Q_L`` as ``(L, S, A)`` with ``record_iterates=True``, else ``(0, S, A)``."""

    def __new__(
        cls,
        q: _F64,
        v: _F64,
        policy: _I64,
        iterations: int,
        residuals: _F64,
        error_bound: float,
        evaluations: int,
        termination: _Termination,
        iterates: _F64,
    ) -> "QIterationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class QIteration(_Settings):
    """Q-iteration (Alg. 3.1/3.2): ``Q_{ℓ+1} = T Q_ℓ`` from ``Q_0 = 0`` until the stopping
    rule holds."""

    tolerance: float
    """ε_QI of the stopping rule (≥ 0; default 1e-9)."""
    stopping: Literal["residual", "distance-to-optimum"]
    """The residual itself, or ``γ/(1−γ)`` times it (the guaranteed distance to Q*)."""
    max_iterations: int
    """Iteration limit (≥ 1; default 10000)."""
    record_iterates: bool
    """Keep every iterate in the result (default False)."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""

    def __new__(
        cls,
        *,
        tolerance: float = 1e-9,
        stopping: Literal["residual", "distance-to-optimum"] = "residual",
        max_iterations: int = 10000,
        record_iterates: bool = False,
        parallelism: _Parallelism = "rayon",
    ) -> "QIteration":
        """Settings of Q-iteration; an unknown keyword or a bad value raises
        :class:`InvalidInputError` naming it."""
    def solve(self, mdp: FiniteMdp, *, observer: _Observer = None) -> QIterationResult:
        """Runs Q-iteration on ``mdp`` with the interpreter released; ``observer(iteration,
        residual)`` is called after every iteration and stops the run by returning False.
        Ctrl-C stops the solver and raises ``KeyboardInterrupt``."""

@final
class PolicyEvaluationResult(_Result):
    """What :meth:`PolicyEvaluation.solve` returns."""

    q: _F64
    """``Q^h``, ``(S, A)``."""
    v: _F64
    """``V^h(x) = Q^h(x, h(x))``, ``(S,)``."""
    policy: _I64
    """The evaluated policy ``h``."""
    iterations: int
    """Sweeps performed (0 for the exact method)."""
    residuals: _F64
    """``‖Q^h_τ − Q^h_{τ−1}‖∞`` per sweep."""
    evaluations: int
    """The notes' cost: ``4 |X||U|`` per sweep (``|X||U|`` for the exact method)."""
    termination: _Termination
    """``converged``, ``iteration-limit`` (the sweep limit) or ``stopped``."""

    def __new__(
        cls,
        q: _F64,
        v: _F64,
        policy: _I64,
        iterations: int,
        residuals: _F64,
        evaluations: int,
        termination: _Termination,
    ) -> "PolicyEvaluationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class PolicyEvaluation(_Settings):
    """Policy evaluation (Alg. 3.4/3.5, or one sparse linear solve): ``Q^h`` of a fixed
    deterministic policy."""

    method: Literal["iterative", "exact"]
    """Sweeps of the policy's Bellman operator, or a sparse LU solve."""
    tolerance: Optional[float]
    """ε_PE of the iterative method (default 1e-9; None for the exact method)."""
    max_sweeps: Optional[int]
    """Sweep limit of the iterative method (default 100000; None for the exact method)."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""
    residual: Literal["q", "v"]
    """What an iterative sweep's residual measures: the change of ``Q`` or of ``V``."""

    def __new__(
        cls,
        *,
        method: Literal["iterative", "exact"] = "iterative",
        tolerance: Optional[float] = 1e-9,
        max_sweeps: Optional[int] = 100000,
        parallelism: _Parallelism = "rayon",
        residual: Literal["q", "v"] = "q",
    ) -> "PolicyEvaluation":
        """Settings of policy evaluation; ``tolerance`` and ``max_sweeps`` apply to the
        iterative method only."""
    def solve(
        self, mdp: FiniteMdp, policy: Sequence[int], *, observer: _Observer = None
    ) -> PolicyEvaluationResult:
        """Evaluates ``policy`` (one action index per state) on ``mdp`` from ``Q = 0``;
        ``observer(sweep, residual)`` sees every sweep."""

@final
class PolicyIterationResult(_Result):
    """What :meth:`PolicyIteration.solve` returns."""

    q: _F64
    """``Q^h`` of the final policy, ``(S, A)``."""
    v: _F64
    """``V^h(x) = Q^h(x, h(x))``, ``(S,)``."""
    policy: _I64
    """The final policy."""
    iterations: int
    """Number of evaluated policies ``L``."""
    policies: _I64
    """The evaluated policies ``h_0 … h_{L−1}``, ``(L, S)``."""
    evaluation_sweeps: _I64
    """Sweeps of each evaluation (0 for exact evaluation), ``(L,)``."""
    residuals: _F64
    """``‖Q^{h_ℓ} − Q^{h_{ℓ−1}}‖∞`` per iteration."""
    policy_changes: _I64
    """States whose action each improvement changed."""
    evaluations: int
    """The notes' cost: sweeps × ``4|X||U|`` + improvements × ``|X||U|``."""
    termination: _Termination
    """``converged`` (the policy is stable), ``iteration-limit`` or ``stopped``."""
    q_history: _F64
    """``Q^{h_ℓ}`` of every iteration as ``(L, S, A)`` with ``record_q=True``, else
    ``(0, S, A)``."""

    def __new__(
        cls,
        q: _F64,
        v: _F64,
        policy: _I64,
        iterations: int,
        policies: _I64,
        evaluation_sweeps: _I64,
        residuals: _F64,
        policy_changes: _I64,
        evaluations: int,
        termination: _Termination,
        q_history: _F64,
    ) -> "PolicyIterationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class PolicyIteration(_Settings):
    """Policy iteration (Alg. 3.3): evaluate ``Q^{h_ℓ}``, improve greedily, until the policy
    is stable."""

    evaluation: Literal["iterative", "exact"]
    """How each policy is evaluated."""
    evaluation_tolerance: Optional[float]
    """ε_PE of each iterative evaluation (default 1e-9; None for exact evaluation)."""
    max_sweeps: Optional[int]
    """Sweep limit of each iterative evaluation (default 100000; None for exact)."""
    max_iterations: int
    """Limit on the number of evaluated policies (default 1000)."""
    initial_policy: Optional[List[int]]
    """``h_0``; None is action 0 in every state."""
    tie_tolerance: Optional[float]
    """Values this close to the best count as tied (None: from the evaluation's accuracy)."""
    warm_start: bool
    """Start each iterative evaluation from the previous ``Q^h`` instead of 0."""
    record_q: bool
    """Keep ``Q^{h_ℓ}`` of every iteration in the result."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""
    improvement: Literal["keep-ties", "first-best"]
    """Keep ``h_ℓ(x)`` when it is tied with the best action, or take the first best action."""
    evaluation_residual: Literal["q", "v"]
    """What each iterative evaluation's residual measures: the change of ``Q`` or of ``V``."""

    def __new__(
        cls,
        *,
        evaluation: Literal["iterative", "exact"] = "iterative",
        evaluation_tolerance: Optional[float] = 1e-9,
        max_sweeps: Optional[int] = 100000,
        max_iterations: int = 1000,
        initial_policy: Optional[Sequence[int]] = None,
        tie_tolerance: Optional[float] = None,
        warm_start: bool = False,
        record_q: bool = False,
        parallelism: _Parallelism = "rayon",
        improvement: Literal["keep-ties", "first-best"] = "keep-ties",
        evaluation_residual: Literal["q", "v"] = "q",
    ) -> "PolicyIteration":
        """Settings of policy iteration."""
    def solve(self, mdp: FiniteMdp, *, observer: _Observer = None) -> PolicyIterationResult:
        """Runs policy iteration on ``mdp``; ``observer(iteration, changed_actions)`` is
        called after every improvement."""

@final
class PolicySearchResult(_Result):
    """What :meth:`PolicySearch.solve` returns."""

    q: _F64
    """``Q_K^h`` of the best policy (K policy backups from 0), ``(S, A)``."""
    v: _F64
    """``Q_K^h(x, h(x))``: the K-step returns of the best policy."""
    policy: _I64
    """The best policy."""
    returns: _F64
    """Its K-step returns from every state."""
    horizon: int
    """The horizon K."""
    policies: int
    """Number of policies scored (``|U|^|X|`` unless stopped)."""
    iterations: int
    """The same number."""
    residuals: _F64
    """Empty: the search has no residuals."""
    evaluations: int
    """The notes' cost: ``3 K |U|^|X| |X|``."""
    termination: _Termination
    """``converged`` (every policy scored) or ``stopped``."""

    def __new__(
        cls,
        q: _F64,
        v: _F64,
        policy: _I64,
        returns: _F64,
        horizon: int,
        policies: int,
        iterations: int,
        residuals: _F64,
        evaluations: int,
        termination: _Termination,
    ) -> "PolicySearchResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class PolicySearch(_Settings):
    """Exhaustive policy search: every deterministic policy scored by its K-step returns from
    every state, the best kept."""

    accuracy: float
    """ε_MC > 0, which gives the horizon K (default 0.01)."""
    horizon: Optional[int]
    """A horizon K of your own instead of the formula's."""
    max_policies: int
    """The largest number of policies the search accepts (default 2^24)."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread."""

    def __new__(
        cls,
        *,
        accuracy: float = 0.01,
        horizon: Optional[int] = None,
        max_policies: int = 16777216,
        parallelism: _Parallelism = "rayon",
    ) -> "PolicySearch":
        """Settings of policy search."""
    def solve(self, mdp: FiniteMdp, *, observer: _Observer = None) -> PolicySearchResult:
        """Scores every policy of ``mdp``; ``observer(block, best_score)`` is called after
        every block of 65536 policies."""

@final
class ValueIterationResult(_Result):
    """What :meth:`ValueIteration.solve` returns."""

    v: _F64
    """The last iterate ``V_K`` (for Gauss–Seidel, after the final pass), ``(S,)``."""
    policy: _I64
    """The first best action of every state in the last sweep."""
    iterations: int
    """Number of iterations ``K``."""
    residuals: _F64
    """The stopping quantity (sup-norm or span of ``V_k − V_{k−1}``) per iteration."""
    termination: _Termination
    """``converged``, ``iteration-limit`` or ``stopped``."""

    def __new__(
        cls,
        v: _F64,
        policy: _I64,
        iterations: int,
        residuals: _F64,
        termination: _Termination,
    ) -> "ValueIterationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class ValueIteration(_Settings):
    """Value iteration on ``V``: ``V_{k+1}(x) = max_u [r̄(x,u) + γ Σ f̃ V_k(x')]`` with Jacobi
    or Gauss–Seidel sweeps, until the change of ``V`` is at most ``tolerance``."""

    tolerance: float
    """ε of the stopping rule (≥ 0; default 1e-9)."""
    stopping: Literal["sup-norm", "span"]
    """The max-norm of the change of ``V``, or its span (MDPToolbox's rule)."""
    max_iterations: int
    """Iteration limit (≥ 1; default 10000)."""
    sweep: Literal["jacobi", "gauss-seidel"]
    """Synchronous sweeps, or in-place sweeps in state order (one thread)."""
    initial_value: Optional[List[float]]
    """``V_0``, one value per state; None is 0."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread for Jacobi sweeps; the results are the same."""

    def __new__(
        cls,
        *,
        tolerance: float = 1e-9,
        stopping: Literal["sup-norm", "span"] = "sup-norm",
        max_iterations: int = 10000,
        sweep: Literal["jacobi", "gauss-seidel"] = "jacobi",
        initial_value: Optional[Sequence[float]] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "ValueIteration":
        """Settings of value iteration."""
    def solve(self, mdp: FiniteMdp, *, observer: _Observer = None) -> ValueIterationResult:
        """Runs value iteration on ``mdp``; ``observer(iteration, residual)`` sees every
        iteration and stops the run by returning False."""

@final
class RelativeValueIterationResult(_Result):
    """What :meth:`RelativeValueIteration.solve` returns."""

    v: _F64
    """The relative values ``W`` of the last iteration (shifted by the gain), ``(S,)``."""
    policy: _I64
    """The first best action of every state in the last iteration."""
    average_reward: float
    """``g + min_x (W − V)(x)``: the average reward per step."""
    iterations: int
    """Number of iterations."""
    residuals: _F64
    """``span(W − V)`` per iteration."""
    termination: _Termination
    """``converged``, ``iteration-limit`` or ``stopped``."""

    def __new__(
        cls,
        v: _F64,
        policy: _I64,
        average_reward: float,
        iterations: int,
        residuals: _F64,
        termination: _Termination,
    ) -> "RelativeValueIterationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class RelativeValueIteration(_Settings):
    """Relative value iteration for the average reward of an undiscounted model (the model's
    ``γ`` is ignored): ``W = T_1 V − g`` until ``span(W − V) ≤ tolerance``."""

    tolerance: float
    """The largest span of ``W − V`` that stops the iteration (default 1e-9)."""
    max_iterations: int
    """Iteration limit (default 10000)."""
    reference_state: Optional[int]
    """The state whose value becomes the gain after each iteration; None is the last state."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""

    def __new__(
        cls,
        *,
        tolerance: float = 1e-9,
        max_iterations: int = 10000,
        reference_state: Optional[int] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "RelativeValueIteration":
        """Settings of relative value iteration."""
    def solve(
        self, mdp: FiniteMdp, *, observer: _Observer = None
    ) -> RelativeValueIterationResult:
        """Runs relative value iteration on ``mdp``; ``observer(iteration, span)`` sees every
        iteration."""

@final
class ModifiedPolicyIterationResult(_Result):
    """What :meth:`ModifiedPolicyIteration.solve` returns."""

    v: _F64
    """The last values, ``(S,)``."""
    policy: _I64
    """The policy of the last improvement."""
    iterations: int
    """Number of iterations (improvements)."""
    residuals: _F64
    """``span(W − V)`` per iteration."""
    evaluation_sweeps: _I64
    """Evaluation sweeps per iteration (0 for the one that converged)."""
    termination: _Termination
    """``converged``, ``iteration-limit`` or ``stopped``."""

    def __new__(
        cls,
        v: _F64,
        policy: _I64,
        iterations: int,
        residuals: _F64,
        evaluation_sweeps: _I64,
        termination: _Termination,
    ) -> "ModifiedPolicyIterationResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class ModifiedPolicyIteration(_Settings):
    """Modified policy iteration: improve, then evaluate the policy by at most
    ``evaluation_sweeps`` sweeps from the improved values, until ``span(W − V) ≤
    tolerance``."""

    tolerance: float
    """The largest ``span(W − V)`` that stops the iteration (default 1e-9)."""
    evaluation_tolerance: float
    """ε_E: an evaluation stops once a sweep changes ``V`` by at most this (default 1e-9)."""
    evaluation_sweeps: int
    """``m``: the most sweeps of each evaluation (default 10)."""
    max_iterations: int
    """Limit on the improvements (default 100000)."""
    initial_value: Optional[List[float]]
    """``V_0``; None is ``(min r̄)/(1−γ)`` for ``γ < 1``, else 0."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""

    def __new__(
        cls,
        *,
        tolerance: float = 1e-9,
        evaluation_tolerance: float = 1e-9,
        evaluation_sweeps: int = 10,
        max_iterations: int = 100000,
        initial_value: Optional[Sequence[float]] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "ModifiedPolicyIteration":
        """Settings of modified policy iteration."""
    def solve(
        self, mdp: FiniteMdp, *, observer: _Observer = None
    ) -> ModifiedPolicyIterationResult:
        """Runs modified policy iteration on ``mdp``; ``observer(iteration, span)`` sees every
        iteration."""

@final
class FiniteHorizonResult(_Result):
    """What :meth:`FiniteHorizon.solve` returns (stage-major: row ``n`` is stage ``n``)."""

    v: _F64
    """``V_0 … V_N``, ``(N+1, S)``; NaN in the stages a stopped run did not compute."""
    policy: _I64
    """``h_0 … h_{N−1}``, ``(N, S)``; −1 in the stages a stopped run did not compute."""
    stages: int
    """Number of stages computed (``N`` unless stopped)."""
    iterations: int
    """The same number."""
    residuals: _F64
    """``‖V_n − V_{n+1}‖∞`` per stage computed, ``n = N−1`` first."""
    evaluations: int
    """``stages · |X||U| (2+|U|)`` function evaluations."""
    termination: _Termination
    """``converged`` (every stage computed) or ``stopped``."""

    def __new__(
        cls,
        v: _F64,
        policy: _I64,
        stages: int,
        iterations: int,
        residuals: _F64,
        evaluations: int,
        termination: _Termination,
    ) -> "FiniteHorizonResult":
        """A result from its fields, in order (what unpickling calls)."""

@final
class FiniteHorizon(_Settings):
    """Finite-horizon backward induction: ``V_N = terminal_values``,
    ``V_n(x) = max_u [r̄(x,u) + γ Σ f̃ V_{n+1}(x')]`` for ``n = N−1 … 0``."""

    horizon: int
    """``N``, the number of stages (≥ 1; default 10)."""
    terminal_values: Optional[List[float]]
    """``V_N``, one value per state; None is 0."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread; the results are the same."""

    def __new__(
        cls,
        *,
        horizon: int = 10,
        terminal_values: Optional[Sequence[float]] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "FiniteHorizon":
        """Settings of backward induction."""
    def solve(self, mdp: FiniteMdp, *, observer: _Observer = None) -> FiniteHorizonResult:
        """Computes the stages of ``mdp`` backwards; ``observer(k, residual)`` sees every
        stage."""

@final
class PlanDecision(_Result):
    """One decision of optimistic planning."""

    action: int
    """The chosen action index."""
    values: _F64
    """``r_u + γ V(child_u)`` of each root action, in rewards rescaled to ``[0, 1]``."""
    expansions: int
    """Expansions performed (fewer than asked when a terminal path was proven best)."""
    depth: int
    """Depth of the deepest node of the tree."""
    evaluations: int
    """The notes' cost: one evaluation of ``f`` and of ``ρ`` per created node."""

    def __new__(
        cls,
        action: int,
        values: _F64,
        expansions: int,
        depth: int,
        evaluations: int,
    ) -> "PlanDecision":
        """A result from its fields, in order (what unpickling calls)."""

@final
class PlannedTrajectory(_Result):
    """A trajectory of receding-horizon control by optimistic planning."""

    states: npt.NDArray[Any]
    """The states ``x_0 … x_{K−1}``: int64 ``(K,)`` (finite) or float64 ``(K, 2)``."""
    actions: _I64
    """The applied action indices, ``(K,)``."""
    rewards: _F64
    """The rewards ``r_1 … r_K``."""
    values: _F64
    """Each decision's root values, ``(K, M)``."""
    final_state: Union[int, _F64]
    """The state reached after the last step."""
    discounted_return: float
    """``Σ_k γ^k r_{k+1}`` over the steps taken."""
    terminated: bool
    """Whether a terminal state ended the trajectory early."""
    evaluations: int
    """The total cost of all decisions."""
    termination: _Termination
    """``converged`` (the steps were taken or a terminal state reached) or ``stopped``."""

    def __new__(
        cls,
        states: npt.NDArray[Any],
        actions: _I64,
        rewards: _F64,
        values: _F64,
        final_state: Union[int, _F64],
        discounted_return: float,
        terminated: bool,
        evaluations: int,
        termination: _Termination,
    ) -> "PlannedTrajectory":
        """A result from its fields, in order (what unpickling calls)."""

@final
class OptimisticPlanning(_Settings):
    """Optimistic planning (Alg. 3.6) for deterministic systems: at every step a look-ahead
    tree grown by ``expansions`` expansions of the b-greedy leaf."""

    expansions: int
    """Expansions ``n`` per decision (≥ 1; default 100)."""
    hold: int
    """Steps each action is held, in the tree and when applied (≥ 1; 1 is Alg. 3.6)."""

    def __new__(cls, *, expansions: int = 100, hold: int = 1) -> "OptimisticPlanning":
        """Settings of optimistic planning."""
    def decide(
        self,
        system: Union[FiniteMdp, System],
        state: Union[int, Sequence[float]],
        *,
        actions: Optional[Sequence[float]] = None,
    ) -> PlanDecision:
        """Plans at ``state`` (an index of a FiniteMdp, or ``[angle, velocity]`` of a System
        driven by the voltages ``actions``, default ``[-u_max, 0, u_max]``)."""
    def control(
        self,
        system: Union[FiniteMdp, System],
        initial: Optional[Union[int, Sequence[float]]] = None,
        steps: Optional[int] = None,
        *,
        actions: Optional[Sequence[float]] = None,
        observer: _Observer = None,
    ) -> PlannedTrajectory:
        """Receding-horizon control from ``initial`` (default: the test state) for ``steps``
        steps (default: 100 for a FiniteMdp, the test trajectory's length for a System);
        ``observer(step, reward)`` sees every step."""

def build_system(spec: str) -> Union[FiniteMdp, System]:
    """The built-in system ``spec`` names (``"name"`` or ``"name:key=value,..."``)."""

def system_names() -> List[str]:
    """The names of the built-in systems."""

def system_info(name: str) -> Dict[str, Any]:
    """The catalog entry of a built-in system: summary, kind and parameters."""

def read_q_table(path: _Path) -> _F64:
    """Reads a Q-table from a ``.json`` or ``.npz`` file into a float64 array ``(S, A)``."""

def write_q_table(q: npt.ArrayLike, path: _Path) -> None:
    """Writes a Q-table ``(S, A)`` and its greedy policy to a ``.json`` or ``.npz`` file; an
    existing file is not overwritten."""

def _restore_finite_mdp(state: Tuple[Any, ...]) -> FiniteMdp:
    """Rebuilds a pickled model (what unpickling calls)."""

def _restore_settings(name: str, text: str) -> Any:
    """Rebuilds pickled settings from the class name and the library's JSON (what unpickling
    calls)."""

__all__ = [
    "Error",
    "FileError",
    "FiniteHorizon",
    "FiniteHorizonResult",
    "FiniteMdp",
    "InvalidInputError",
    "ModifiedPolicyIteration",
    "ModifiedPolicyIterationResult",
    "OptimisticPlanning",
    "PlanDecision",
    "PlannedTrajectory",
    "PolicyEvaluation",
    "PolicyEvaluationResult",
    "PolicyIteration",
    "PolicyIterationResult",
    "PolicySearch",
    "PolicySearchResult",
    "QIteration",
    "QIterationResult",
    "RelativeValueIteration",
    "RelativeValueIterationResult",
    "SingularError",
    "System",
    "ValueIteration",
    "ValueIterationResult",
    "__version__",
    "_restore_finite_mdp",
    "_restore_settings",
    "build_system",
    "read_q_table",
    "system_info",
    "system_names",
    "write_q_table",
]
