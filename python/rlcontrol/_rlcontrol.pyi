"""Type stubs of ``rlcontrol._rlcontrol``, the compiled part of rlcontrol (re-exported by
``rlcontrol``)."""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt

__version__: str
"""The version of the package (the Rust crates' version)."""

_Path = Union[str, "os.PathLike[str]"]
_Observer = Optional[Callable[[int, float], Optional[bool]]]
_Parallelism = Literal["rayon", "sequential"]
_Termination = Literal["converged", "iteration-limit", "oscillating", "diverged", "stopped"]
#: Discrete actions of a continuous system: numbers (one input: voltages, forces), or rows of
#: numbers — a list of lists or an ``(M, D)`` array — for a system of ``D`` inputs (the robot
#: arm's torque pairs ``[[τ₁, τ₂], ...]``). Ragged or non-finite lists raise InvalidInputError.
_Actions = Union[Sequence[float], Sequence[Sequence[float]], npt.ArrayLike]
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
    def write(self, path: _Path, overwrite: bool = False) -> None:
        """Writes the model to a ``.npz`` or ``.json`` file (by extension), atomically; an
        existing file is replaced only with ``overwrite`` (else :class:`FileError`)."""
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
        """The name of the built-in system (``'dc-motor'``, ``'pendulum'``, ``'car-on-hill'``)."""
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
    def actions(self) -> Union[List[float], List[List[float]]]:
        """The discrete actions (voltages) of the library's Q-based methods; lists of two
        torques for the robot arm."""
    @property
    def sampling_time(self) -> float:
        """The sampling time ``Ts`` in seconds."""
    def __eq__(self, value: object, /) -> bool:
        """Whether ``other`` is the same system with the same parameters."""

class _Settings:
    """What every settings class has: attributes for its keywords, ``to_dict``,
    ``replace``, ``repr``, ``==``, ``hash`` and pickling. Settings are immutable:
    assigning or deleting an attribute raises ``AttributeError`` pointing to ``replace``."""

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
        tolerance: float = 1e-09,
        stopping: Literal["residual", "distance-to-optimum"] = "residual",
        max_iterations: int = 10000,
        record_iterates: bool = False,
        parallelism: _Parallelism = "rayon",
        single_precision_gather: bool = False,
    ) -> "QIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε_QI` of the stopping rule (≥ 0).

        ``stopping``: Which quantity is compared with the tolerance.

        ``max_iterations``: Iteration limit `L_max` (≥ 1).

        ``record_iterates``: Keep every iterate `Q_1, …, Q_L` in the result.

        ``parallelism``: Rayon or one thread (the results are the same).

        ``single_precision_gather``: Opt-in: the first sweeps gather the successor values
          `V(x')` from a copy of `V` rounded to `f32` (half the bytes of the random reads of a
          sweep, which dominate beyond the cache; `Q`, `V` and the sums stay `f64`). Such a
          sweep is off the exact one by at most `δ = γ 2⁻²⁴ ‖V‖∞`, so its residual stalls near
          `2δ`; once the residual is at most `64 δ` or meets the stopping rule, the remaining
          sweeps gather in `f64`. The last sweep is thus always exact, and the stopping rule and
          `QIterationResult::error_bound` keep their meaning (`‖Q_L − Q*‖∞ ≤ γ/(1−γ) ‖Q_L −
          Q_{L−1}‖∞`); the iterates, their number and `Q_L` differ from the `f64` run's within
          that bound. `false` (the default) keeps the `f64` sweeps throughout, bit for bit as
          before."""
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
        method: Literal["iterative", "exact", "krylov"] = "iterative",
        tolerance: Optional[float] = 1e-09,
        max_sweeps: Optional[int] = 100000,
        parallelism: _Parallelism = "rayon",
        residual: Literal["q", "v"] = "q",
    ) -> "PolicyEvaluation":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``method``: Sweeps of the policy's Bellman operator (Alg. 3.4/3.5), one sparse LU solve,
          or BiCGSTAB on `(I − γ P_h) V = r_h`.

        ``tolerance``: `ε_PE` (≥ 0) of the iterative method, `ε` on the residual (> 0) of the
          Krylov method; None with the exact method.

        ``max_sweeps``: Sweep limit of the iterative method, iteration limit of the Krylov
          method (≥ 1); None with the exact method.

        ``parallelism``: Rayon or one thread (iterative sweeps; the results are the same).

        ``residual``: Which residual the iterative method compares with its tolerance (`Q`, the
          default, or `V`); the exact method ignores it."""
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
        evaluation: Literal["iterative", "exact", "krylov"] = "iterative",
        evaluation_tolerance: Optional[float] = 1e-09,
        max_sweeps: Optional[int] = 100000,
        max_iterations: int = 1000,
        initial_policy: Optional[Sequence[int]] = None,
        tie_tolerance: Optional[float] = None,
        warm_start: bool = False,
        record_q: bool = False,
        parallelism: _Parallelism = "rayon",
        accept_sweep_limit: bool = False,
        evaluation_residual: Literal["q", "v"] = "q",
        improvement: Literal["keep-ties", "first-best", "first-best-on-values"] = "keep-ties",
    ) -> "PolicyIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``evaluation``: Sweeps of the policy's Bellman operator (Alg. 3.4/3.5), one sparse LU
          solve, or BiCGSTAB on `(I − γ P_h) V = r_h`.

        ``evaluation_tolerance``: `ε_PE` (≥ 0) of the iterative method, `ε` on the residual (>
          0) of the Krylov method; None with the exact method.

        ``max_sweeps``: Sweep limit of the iterative method, iteration limit of the Krylov
          method (≥ 1); None with the exact method.

        ``max_iterations``: Limit on the number of evaluated policies (≥ 1).

        ``initial_policy``: `h_0`; `None` is the constant policy of action 0
          (`greedy_on_rewards` gives MDPToolbox's).

        ``tie_tolerance``: Values within this distance of the best count as tied
          (`Improvement::KeepTies`). `None`: `2γ ε_PE / (1−γ)` (the accuracy of an iterative or
          Krylov evaluation; `2 ε_PE` when `γ = 1`, where that bound is infinite) or `1e-12 ·
          max(1, ‖Q‖∞)` for the exact method.

        ``warm_start``: Start each iterative or Krylov evaluation from the previous `Q^h`
          instead of 0 (the notes' sweep counts assume 0).

        ``record_q``: Keep `Q^{h_ℓ}` of every iteration in the result.

        ``parallelism``: Rayon or one thread (the results are the same).

        ``accept_sweep_limit``: Go on with the last iterate of an iterative evaluation that
          reaches its sweep limit before its tolerance, as MDPToolbox does; `false` (the
          default) makes that an `Error::Unsupported`.

        ``evaluation_residual``: Which residual an iterative evaluation compares with its
          tolerance: `Q` (default) or `V`.

        ``improvement``: How the improvement chooses among tied actions."""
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
    max_backups: int
    """The most work the search accepts, in successor terms of the K-step backups (default
    10^11): a horizon of γ near 1 over many policies is refused before the search starts."""
    parallelism: _Parallelism
    """Rayon's thread pool or one thread."""

    def __new__(
        cls,
        *,
        accuracy: float = 0.01,
        horizon: Optional[int] = None,
        max_policies: int = 16777216,
        max_backups: int = 100000000000,
        parallelism: _Parallelism = "rayon",
    ) -> "PolicySearch":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``accuracy``: `ε_MC` (> 0): the accuracy of the K-step returns.

        ``horizon``: A horizon to use instead of the formula's (required when `γ = 1`, where the
          formula does not apply).

        ``max_policies``: The largest number of policies the search accepts.

        ``max_backups``: The most work the search accepts, in successor terms of the K-step
          backups (`K |U|^|X|` times the successors of a policy's rows): a long horizon (γ near
          1) or many policies are refused before the search starts instead of running for days.

        ``parallelism``: Rayon or one thread."""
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
        tolerance: float = 1e-09,
        stopping: Literal["sup-norm", "span"] = "sup-norm",
        max_iterations: int = 10000,
        sweep: Literal["jacobi", "gauss-seidel"] = "jacobi",
        initial_value: Optional[Sequence[float]] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "ValueIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε` of the stopping rule (≥ 0).

        ``stopping``: Which size of the change is compared with the tolerance.

        ``max_iterations``: Iteration limit (≥ 1).

        ``sweep``: Jacobi (synchronous) or Gauss–Seidel (in place) sweeps.

        ``initial_value``: `V_0`, one value per state; `None` is 0.

        ``parallelism``: Rayon or one thread for Jacobi sweeps (the results are the same);
          Gauss–Seidel sweeps always run on one thread."""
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
        tolerance: float = 1e-09,
        max_iterations: int = 10000,
        reference_state: Optional[int] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "RelativeValueIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: The largest span of `W − V` that stops the iteration (≥ 0).

        ``max_iterations``: Iteration limit (≥ 1).

        ``reference_state``: The state whose value becomes the gain `g` after each iteration;
          `None` is the last state (MDPToolbox's choice).

        ``parallelism``: Rayon or one thread (the results are the same)."""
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
    v_estimate: _F64
    """The estimate of ``V*`` in the middle of the span rule's bounds (Puterman §6.6),
    ``W + γ/(1−γ)·(min + max)(W − V)/2``; ``v`` may be off ``V*`` by a constant (as
    pymdptoolbox's ``V`` is). Empty for ``γ = 1``."""
    error_bound: float
    """The largest distance of ``v_estimate`` from ``V*``, ``γ/(1−γ)·span(W − V)/2``."""

    def __new__(
        cls,
        v: _F64,
        policy: _I64,
        iterations: int,
        residuals: _F64,
        evaluation_sweeps: _I64,
        termination: _Termination,
        v_estimate: _F64,
        error_bound: float,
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
        tolerance: float = 1e-09,
        evaluation_tolerance: float = 1e-09,
        evaluation_sweeps: int = 10,
        max_iterations: int = 100000,
        initial_value: Optional[Sequence[float]] = None,
        parallelism: _Parallelism = "rayon",
    ) -> "ModifiedPolicyIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: The largest `span(W − V)` that stops the iteration (≥ 0).

        ``evaluation_tolerance``: `ε_E`: an evaluation stops once a sweep changes `V` by at most
          this in max-norm (≥ 0).

        ``evaluation_sweeps``: `m`: the most sweeps of each evaluation (≥ 1).

        ``max_iterations``: Limit on the iterations (improvements) (≥ 1).

        ``initial_value``: `V_0`, one value per state; `None` is `(min r̄)/(1−γ)` for `γ < 1`,
          else 0.

        ``parallelism``: Rayon or one thread (the results are the same)."""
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
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``horizon``: `N`, the number of stages (≥ 1).

        ``terminal_values``: `V_N`, one value per state; `None` is 0.

        ``parallelism``: Rayon or one thread (the results are the same)."""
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

    def __new__(
        cls,
        *,
        expansions: int = 100,
        hold: int = 1,
    ) -> "OptimisticPlanning":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``expansions``: Number of expansions `n` per decision (≥ 1).

        ``hold``: Steps each action is held, in the tree and when applied (≥ 1; 1 is Alg. 3.6;
          the pendulum needs about 10)."""
    def decide(
        self,
        system: Union[FiniteMdp, System],
        state: Union[int, Sequence[float]],
        *,
        actions: Optional[_Actions] = None,
    ) -> PlanDecision:
        """Plans at ``state`` (an index of a FiniteMdp, or ``[angle, velocity]`` of a System
        driven by the voltages ``actions``, default ``[-u_max, 0, u_max]``; for the robot
        arm its four coordinates and rows of two torques, default the 9 pairs)."""
    def control(
        self,
        system: Union[FiniteMdp, System],
        initial: Optional[Union[int, Sequence[float]]] = None,
        steps: Optional[int] = None,
        *,
        actions: Optional[_Actions] = None,
        observer: _Observer = None,
    ) -> PlannedTrajectory:
        """Receding-horizon control from ``initial`` (default: the test state) for ``steps``
        steps (default: 100 for a FiniteMdp, the test trajectory's length for a System);
        ``observer(step, reward)`` sees every step."""

@final
class StochasticPlanDecision(_Result):
    """One decision of stochastic optimistic planning; bounds in rewards rescaled to
    ``[0, 1]`` per step."""

    action: int
    """The chosen action index, ``argmax_u L(x_0, u)`` (ties to the first)."""
    lower: _F64
    """The lower bound ``L(x_0, u)`` of each root action."""
    upper: _F64
    """The upper bound ``U(x_0, u)`` of each root action."""
    root_lower: float
    """``max_u L(x_0, u)``."""
    root_upper: float
    """``max_u U(x_0, u)``."""
    expansions: int
    """Expansions performed (fewer than asked when the optimistic plan became exact)."""
    depth: int
    """Depth of the deepest state node (closed loop) or action sequence (open loop)."""
    evaluations: int
    """The notes' cost: one evaluation of ``f̃`` and of ``ρ̃`` per successor entry read."""

    def __new__(
        cls,
        action: int,
        lower: _F64,
        upper: _F64,
        root_lower: float,
        root_upper: float,
        expansions: int,
        depth: int,
        evaluations: int,
    ) -> "StochasticPlanDecision":
        """A result from its fields, in order (what unpickling calls)."""

@final
class StochasticOptimisticPlanning(_Settings):
    """Optimistic planning for stochastic finite MDPs with a receding horizon: ``expansions``
    expansions of the optimistic leaf, then the action of largest lower bound.
    ``lookahead="closed-loop"`` is OP-MDP (Buşoniu & Munos 2012); ``"open-loop"`` plans over
    action sequences under their exact state distributions (OLOP, Bubeck & Munos 2010, with a
    known model)."""

    expansions: int
    """Expansions ``n`` per decision (≥ 1; default 100)."""
    lookahead: Literal["closed-loop", "open-loop"]
    """The tree: closed loop (OP-MDP, the default) or open loop."""
    seed: int
    """Seed of the draws of the controlled model's successors in ``control``."""

    def __new__(
        cls,
        *,
        expansions: int = 100,
        lookahead: Literal["closed-loop", "open-loop"] = "closed-loop",
        seed: int = 0,
    ) -> "StochasticOptimisticPlanning":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``expansions``: Number of expansions `n` per decision (≥ 1).

        ``lookahead``: Closed-loop (OP-MDP) or open-loop tree.

        ``seed``: Seed of the generator that draws the successors of the controlled model in a
          closed loop (planning itself is deterministic)."""
    def decide(self, system: FiniteMdp, state: int) -> StochasticPlanDecision:
        """Plans at the state index ``state`` of ``system`` (γ < 1)."""
    def control(
        self,
        system: FiniteMdp,
        initial: Optional[int] = None,
        steps: Optional[int] = None,
        *,
        observer: _Observer = None,
    ) -> PlannedTrajectory:
        """Receding-horizon control from ``initial`` (default: the first initial state) for
        ``steps`` steps (default 100), successors drawn with ``seed``; the trajectory's
        ``values`` are the lower bounds. ``observer(step, reward)`` sees every step."""

def build_system(spec: str) -> Union[FiniteMdp, System]:
    """The built-in system ``spec`` names (``"name"`` or ``"name:key=value,..."``)."""

def system_names() -> List[str]:
    """The names of the built-in systems."""

def system_info(name: str) -> Dict[str, Any]:
    """The catalog entry of a built-in system: summary, kind and parameters."""

def value_iteration_bound(
    mdp: FiniteMdp, epsilon: float, initial_value: Optional[npt.ArrayLike] = None
) -> int:
    """MDPToolbox's bound on the iterations value iteration needs for an ``epsilon``-optimal
    policy with the span rule (Puterman 1994, Theorem 6.6.6): ``k = 1 − Σ_x' min_{x,u}
    f̃(x,u,x')``, ``s = span(T V_0 − V_0)``, ``K = ⌈log(ε(1−γ)/γ / s) / log(γ k)⌉``, at least 1
    (1 where the formula is undefined). ``initial_value`` is ``V_0`` (None: 0). Needs
    ``mdp.gamma < 1`` and ``epsilon > 0`` (else :class:`InvalidInputError`)."""

def preset(system: str, algorithm: str) -> Dict[str, Any]:
    """The experiment of ``algorithm`` on ``system`` at the library's defaults, as the dict an
    experiment file would hold (``rlcontrol learn SYSTEM --algorithm ALGORITHM
    --show-settings`` prints the same)."""

def gym_preset() -> Dict[str, Any]:
    """The defaults of ``rlcontrol.gym`` on any Gymnasium environment: ``trials``, ``gamma``,
    ``rbf_centres`` (per observation coordinate), ``samples``, ``seed``."""

def read_q_table(path: _Path) -> _F64:
    """Reads a Q-table from a ``.json`` or ``.npz`` file into a float64 array ``(S, A)``."""

def reproduce(
    section: Optional[str] = None,
    report: Optional[_Path] = None,
    overwrite: bool = False,
    progress: Optional[Callable[[str], Any]] = None,
    thorough: bool = False,
) -> str:
    """Runs the literature's reference sections (``rlcontrol reproduce``; ``section`` as its
    ``--section``, all when None) and, with ``report`` a directory, writes the report page
    there (an existing page is refused unless ``overwrite``). ``progress`` is called with each
    finished check as a JSON object; ``thorough`` adds the slow distributions (``--thorough``). Returns the summary of ``rlcontrol reproduce --json`` as
    JSON, with ``report`` and ``figures`` added; ``rlcontrol.reproduce`` wraps it."""

def write_q_table(q: npt.ArrayLike, path: _Path, overwrite: bool = False) -> None:
    """Writes a Q-table ``(S, A)`` and its greedy policy to a ``.json`` or ``.npz`` file,
    atomically; an existing file is replaced only with ``overwrite`` (else :class:`FileError`)."""

def _restore_finite_mdp(state: Tuple[Any, ...]) -> FiniteMdp:
    """Rebuilds a pickled model (what unpickling calls)."""

def _restore_settings(name: str, text: str) -> Any:
    """Rebuilds pickled settings from the class name and the library's JSON (what unpickling
    calls)."""

def settings_schema(name: Optional[str] = None) -> Any:
    """The keywords of the settings class ``name`` (``"QIteration"``, ``"QLearning"``, ...) in
    the order of its constructor, each a dict with its ``name``, ``default`` (what
    ``to_dict()`` of the default settings holds), ``type`` (the library's type in short:
    ``number``, ``integer``, ``boolean``, ``"a" | "b"``, ``[T]``, ``T | null``, or a structured
    type such as ``Schedule``), ``description`` (the doc comment of the library's field) and
    ``choices`` (pairs of a name and its meaning); without a name, a dict of every settings
    class's keywords. ``rlcontrol`` gives each class its ``__signature__`` and docstring
    section from it."""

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
    "settings_schema",
    "system_info",
    "system_names",
    "value_iteration_bound",
    "write_q_table",
]

# The engine of the Gymnasium environments (see rlcontrol.envs and rlcontrol.vector).

@final
class VectorEnvironment:
    """``N`` copies of a system of the library stepped together in Rust: the engine of
    :class:`rlcontrol.envs.SystemEnv` (one copy) and :class:`rlcontrol.vector.RustVectorEnv`.
    Copy ``i`` is seeded by ``seed + i``; a step after a copy's episode ended resets that copy
    (next-step autoreset). Pickles and deep-copies with its generators."""

    def __init__(
        self,
        system: Union[str, FiniteMdp],
        num_envs: int = 1,
        max_steps: Optional[int] = None,
        discrete_actions: bool = False,
        actions: Optional[_Actions] = None,
        initial: Literal["default", "test", "evaluation"] = "default",
        seed: int = 0,
    ) -> None:
        """``system``: a built-in system's specification (``"dc-motor"``,
        ``"forest:states=10"``) or a FiniteMdp; ``actions``: the discrete actions of a
        continuous system (default: its preset's), voltages or, for the robot arm, rows of
        two torques. The arm's continuous action is its two torques: ``step`` takes float64
        ``(N, 2)`` actions."""
    @property
    def num_envs(self) -> int:
        """Number of copies ``N``."""
    @property
    def is_finite(self) -> bool:
        """Whether observations are state indices (a finite MDP)."""
    @property
    def max_steps(self) -> Optional[int]:
        """The step limit of an episode (``None``: none)."""
    @property
    def discrete_actions(self) -> bool:
        """Whether a continuous system takes discrete actions."""
    @property
    def initial(self) -> str:
        """How first states are drawn: ``default``, ``test`` or ``evaluation``."""
    @property
    def spec(self) -> Optional[str]:
        """The built-in system's specification (``None`` for a FiniteMdp)."""
    @property
    def num_actions(self) -> Optional[int]:
        """Number of discrete actions (``None`` for a continuous action)."""
    @property
    def action_values(self) -> Union[List[float], List[List[float]]]:
        """The discrete actions of a continuous system: voltages, or the robot arm's torque
        pairs as lists of two floats."""
    @property
    def action_bounds(
        self,
    ) -> Optional[Union[Tuple[float, float], Tuple[List[float], List[float]]]]:
        """``(−u_max, u_max)`` of a continuous system; ``([low…], [high…])`` per input for a
        system of several inputs (the robot arm: ``([-1.5, -1], [1.5, 1])``)."""
    @property
    def num_states(self) -> Optional[int]:
        """Number of states of a finite system."""
    @property
    def state_bounds(self) -> Optional[Tuple[List[float], List[float]]]:
        """The state box ``(low, high)`` of a continuous system."""
    @property
    def gamma(self) -> float:
        """The system's discount factor."""
    @property
    def reward_range(self) -> Tuple[float, float]:
        """Bounds of a step's reward."""
    @property
    def test_state(self) -> Union[int, List[float]]:
        """The literature's test state."""
    @property
    def terminal_states(self) -> List[bool]:
        """Terminal flag of every state of a finite system."""
    @property
    def sampling_time(self) -> Optional[float]:
        """The preset's sampling time (s) of a continuous system."""
    @property
    def trial_steps(self) -> Optional[int]:
        """The preset's learning-trial length of a continuous system."""
    @property
    def evaluation_states(self) -> List[List[float]]:
        """The preset's evaluation set of a continuous system."""
    def seed(self, i: int, seed: int) -> None:
        """Reseeds copy ``i``'s generator."""
    def reset(
        self, i: int, initial: Optional[str] = None, state: Optional[Any] = None
    ) -> Union[int, npt.NDArray[np.float64]]:
        """Resets copy ``i`` (to ``state``, or drawn from ``initial``) and returns its observation."""
    def observation(self, i: int) -> Union[int, npt.NDArray[np.float64]]:
        """Copy ``i``'s observation."""
    def step_one(self, action: Any) -> Tuple[Union[int, npt.NDArray[np.float64]], float, bool, bool]:
        """Steps the one copy: ``(observation, reward, terminated, truncated)``."""
    def observations(self, observations: npt.NDArray[Any]) -> None:
        """Writes every copy's observation (int64 ``(N,)`` or float64 ``(N, 2)``)."""
    def step(
        self,
        actions: npt.NDArray[Any],
        observations: npt.NDArray[Any],
        rewards: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
    ) -> None:
        """Steps every copy (int64 or float64 actions) into the given buffers."""
    def finite_mdp(self) -> FiniteMdp:
        """The finite MDP simulated (finite systems)."""
    def toy_text_model(self) -> Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]]:
        """The model as Gymnasium's toy-text ``P``: ``{s: {a: [(p, s', r, terminated)]}}``."""

def gridworld_from_text(text: str, reward: float = 1.0, gamma: float = ...) -> FiniteMdp:
    """The finite MDP of a gridworld map given as text (``S`` start, ``G`` goal, ``#`` wall)."""

# Parameter sweeps (see rlcontrol.sweeps).

@final
class SweepOutcome:
    """A finished sweep (``SweepPlan.run`` or ``SweepPlan.assemble``), ready for
    ``SweepPlan.write``."""

    @property
    def cells(self) -> int:
        """How many cells ran (fewer than the sweep's when it was stopped)."""
    def table_csv(self) -> str:
        """The tidy table as CSV text (``sweep.csv``): one row per cell, run and trial."""

@final
class SweepPlan:
    """The cells of an experiment file with a ``[sweep]`` table (the library's ``Sweep``):
    every combination of the swept values, each running the experiment's seeded runs. It runs
    whole (:meth:`run`, as ``rlcontrol run`` does) or block by block (:meth:`run_block`, one
    cell and range of runs at a time, e.g. as Ray tasks), and :meth:`assemble` puts the blocks
    together bit for bit. Pickles (its TOML text and overrides)."""

    def __init__(
        self,
        text: str,
        *,
        runs: Optional[int] = None,
        trials: Optional[int] = None,
        seed: Optional[int] = None,
    ) -> None:
        """A sweep from TOML text; ``runs``, ``trials`` and ``seed`` override every cell's."""
    @staticmethod
    def from_json(
        json: str,
        *,
        runs: Optional[int] = None,
        trials: Optional[int] = None,
        seed: Optional[int] = None,
    ) -> "SweepPlan":
        """A sweep from the JSON text of an experiment dictionary (keys as in the TOML file)."""
    @property
    def parameters(self) -> List[str]:
        """The swept settings' dotted paths (``algorithm.lambda``), the first varying slowest."""
    @property
    def cells(self) -> List[Dict[str, Any]]:
        """One dict per cell: ``index``, ``label``, ``runs`` and ``values`` (path → value)."""
    @property
    def online(self) -> bool:
        """Whether the cells are online (continuous-system) experiments, whose blocks need the
        cell's reference return (:meth:`block_reference` of its first block)."""
    @property
    def output_directory(self) -> Optional[str]:
        """The file's ``output.directory``, if it names one."""
    @property
    def total_trials(self) -> int:
        """The trials of all cells together."""
    def files(self, out: _Path) -> List[str]:
        """Every file :meth:`write` writes into ``out``."""
    def run_block(
        self,
        cell: int,
        start: int,
        stop: int,
        *,
        reference: Optional[float] = None,
        threads: Optional[int] = None,
        observer: _Observer = None,
    ) -> bytes:
        """Runs runs ``start..stop`` of cell ``cell``, seeded as in the whole sweep, on
        ``threads`` worker threads (all cores when ``None``); returns the block as MessagePack
        bytes for :meth:`assemble`."""
    @staticmethod
    def block_reference(block: bytes) -> Optional[float]:
        """The reference return inside a block of an online cell (``None`` for a tabular one)."""
    def assemble(self, blocks: Sequence[Tuple[int, bytes]]) -> SweepOutcome:
        """The outcome from ``(cell, block)`` pairs whose blocks hold, in list order for each
        cell, all its runs in run order: bit for bit what :meth:`run` gives."""
    def run(self, *, observer: _Observer = None) -> SweepOutcome:
        """Runs every cell here (each cell's runs in parallel in Rust)."""
    def write(
        self,
        outcome: SweepOutcome,
        out: _Path,
        *,
        seconds: float = 0.0,
        overwrite: bool = False,
    ) -> Dict[str, Any]:
        """Writes ``sweep.csv``, ``sweep.json`` and the plots into ``out`` — the files of
        ``rlcontrol run`` — and returns the summary. Existing files are kept unless
        ``overwrite``."""
    def refuse_existing(self, out: _Path, overwrite: bool = False) -> None:
        """Raises :class:`FileError` when a file :meth:`write` would write exists in ``out``
        and not ``overwrite``."""

# The control benchmark matrix (see rlcontrol.benchmarks).
def benchmark_spec(
    systems: Optional[List[str]] = None,
    methods: Optional[List[str]] = None,
    seeds: int = 10,
    seed: int = 0,
) -> str:
    """The checked spec of a part of the matrix as JSON text (every system and method when None)."""

def benchmark_cell(system: str, method: str, seeds: int, seed: int, *, threads: Optional[int] = None) -> bytes:
    """Runs one cell at its defaults over the seeds; the cell as MessagePack bytes."""

def benchmark_run(spec: str, *, observer: Optional[Callable[[int, float], Any]] = None) -> bytes:
    """Runs the matrix of the spec here; the result as MessagePack bytes."""

def benchmark_assemble(spec: str, cells: List[bytes], seconds: float) -> bytes:
    """The result of the spec from its cells' bytes, in the spec's order."""

def benchmark_text(result: bytes) -> Tuple[str, str]:
    """The result as JSON text and as the table ``rlcontrol benchmark`` prints."""

def benchmark_refuse_existing(spec: str, out: _Path, overwrite: bool = False) -> None:
    """Raises FileError when a file of the benchmark exists in ``out`` and not ``overwrite``."""

def benchmark_write(result: bytes, out: _Path, overwrite: bool = False) -> List[str]:
    """Writes benchmark.csv, benchmark.json and the page; returns the files written."""

def restore_sweep_plan(
    text: str, runs: Optional[int], trials: Optional[int], seed: Optional[int]
) -> SweepPlan:
    """Rebuilds a pickled :class:`SweepPlan`."""

# rlcontrol.gym: the library's learners on Gymnasium environments (see rlcontrol.gym).

def _gym_learn(
    env: Any,
    algorithm: str,
    settings: str,
    *,
    gamma: float,
    trials: int,
    max_steps: int,
    seed: int,
    actions: List[Any],
    states: Optional[int] = None,
    low: Optional[List[float]] = None,
    high: Optional[List[float]] = None,
    basis: Optional[str] = None,
    reset_options: Optional[Dict[str, Any]] = None,
    on_episode: Optional[Callable[[int, float, int, bool, bool], Any]] = None,
    total_timesteps: Optional[int] = None,
) -> Dict[str, Any]:
    """An online learner of the library driving the Python environment ``env`` (use
    :func:`rlcontrol.gym.learn`): ``on_episode(episode, return, length, terminated,
    truncated)`` after every episode (``False`` stops the run); the run ends after the episode
    in which ``total_timesteps`` steps are reached. The dict holds ``q``, ``returns``,
    ``lengths``, ``terminated``, ``truncated``, ``steps``, ``settings``, ``termination`` and
    ``stopped_by`` (``"callback"``, ``"total_timesteps"`` or None)."""

def _gym_fit(
    x: npt.NDArray[np.float64],
    u: npt.NDArray[np.int64],
    r: npt.NDArray[np.float64],
    x_next: npt.NDArray[np.float64],
    terminal: npt.NDArray[np.bool_],
    *,
    algorithm: str,
    approximator: str,
    low: List[float],
    high: List[float],
    gamma: float,
    num_actions: int,
) -> Dict[str, Any]:
    """Fitted Q-iteration or LSPI on samples (use :func:`rlcontrol.gym.learn`)."""

def _restore_learned(kind: str, text: str) -> Any:
    """A ``QFunction``, ``ValueFunction`` or ``Policy`` (``kind``) from the library's serde JSON
    ``text`` (what their pickles hold, and :meth:`QFunction.to_dict` as JSON)."""

# The learners, the offline approximate methods and what they learn.

_Schedule = Union[float, Dict[str, Any]]
"""A number (the constant schedule) or a schedule dict such as ``{'kind': 'exponential',
'initial': 1.0, 'decay': 0.99, 'per': 'trial'}`` (kinds ``constant``, ``inverse``,
``exponential``; ``per`` is ``step``, ``trial`` or ``visit``)."""
_Exploration = Union[float, Dict[str, Any]]
"""ε of ε-greedy (a number), or a dict: ``{'kind': 'epsilon-greedy', 'epsilon': schedule,
'random_ties': False}``, ``{'kind': 'boltzmann', 'temperature': schedule}``,
``{'kind': 'greedy'}``."""
_Approximator = Union[str, Dict[str, Any]]
"""An approximator: a name with its defaults (``'llr'``, ``'extra-trees'``, ``'one-hot'``) or a
dict such as ``{'kind': 'rbf', 'centres': [15, 9], 'width_factor': 1.0}``; kinds
``triangular`` (centres), ``rbf`` (centres, width_factor), ``tiles`` (tiles, tilings),
``polynomial`` (degree), ``fourier`` (order), ``one-hot``, ``llr`` (neighbours, weights),
``extra-trees`` (trees, min_samples_split, max_features, min_samples_leaf, seed)."""
_TrialObserver = Optional[Callable[[int, float], Optional[bool]]]
"""``f(trial, discounted_return)`` after every trial (from 1); returning False stops."""
_States = npt.ArrayLike
"""States ``(N, D)``, one state ``(D,)``, or for ``D = 1`` also ``(N,)`` and a number."""
_Bounds = Optional[Tuple[Sequence[float], Sequence[float]]]

@final
class Trajectory(_Result):
    """A simulated trajectory (:meth:`Policy.rollout`, :attr:`ControlRun.trajectory`)."""

    states: _F64
    """The states ``x_0 … x_K``, ``(K+1, D)``."""
    actions: _F64
    """The applied actions ``u_0 … u_{K−1}`` as action values, ``(K,)``; ``(K, D)`` for
    actions of ``D`` inputs (the robot arm's torque pairs)."""
    rewards: _F64
    """The rewards ``r_1 … r_K``, ``(K,)``."""
    discounted_return: float
    """``Σ_k γ^k r_{k+1}`` with the system's γ."""
    terminated: bool
    """Whether the last state is terminal."""
    sampling_time: float
    """The system's sampling time in seconds (NaN for a finite MDP)."""

    def __new__(
        cls,
        states: _F64,
        actions: _F64,
        rewards: _F64,
        discounted_return: float,
        terminated: bool,
        sampling_time: float,
    ) -> "Trajectory":
        """A trajectory from its fields, in order (what unpickling calls)."""
    def plot(self, **options: Any) -> Any:
        """The state components, the action and the reward against time, one panel each
        (a matplotlib Figure; :func:`rlcontrol.plotting.plot_trajectory`)."""

@final
class QFunction:
    """A learned ``Q̂(x, u_j)`` over discrete actions (linear, LLR or extra-trees), evaluated
    in Rust with the interpreter released; pickles and compares by contents."""

    def __call__(
        self, states: _States, actions: Optional[npt.ArrayLike] = None
    ) -> Union[_F64, float]:
        """``Q̂(x, u)`` for every action, ``(N, M)`` (``(M,)`` for one state); with
        ``actions`` (indices, or action values) ``Q̂(x_i, u_i)``, ``(N,)``."""
    def values(self, states: _States) -> Union[_F64, float]:
        """``V̂(x) = max_u Q̂(x, u)``, ``(N,)`` (a float for one state)."""
    @overload
    def greedy(self) -> "Policy": ...
    @overload
    def greedy(self, states: _States) -> Union[_I64, int]: ...
    def greedy(self, states: Optional[_States] = None) -> Union["Policy", _I64, int]:
        """Without ``states``, the greedy policy ``argmax_u Q̂(x, u)`` (ties to the first
        action); with ``states``, its action indices, ``(N,)`` (an int for one state)."""
    @property
    def kind(self) -> Literal["linear", "llr", "extra-trees", "rbf-policy"]:
        """The kind of approximator."""
    @property
    def dimension(self) -> int:
        """The state dimension ``D``."""
    @property
    def num_actions(self) -> int:
        """The number of discrete actions ``M``."""
    @property
    def action_values(self) -> _F64:
        """The values of the discrete actions, ``(M,)``; ``(M, D)`` for actions of ``D``
        inputs (the robot arm's torque pairs)."""
    @property
    def theta(self) -> Optional[_F64]:
        """A linear approximator's parameters (``θ[j·N + i]`` for basis function ``i`` and
        action ``j``); None for LLR and extra-trees."""
    def to_dict(self) -> Dict[str, Any]:
        """Everything it holds as plain Python values (what pickling stores)."""
    def __eq__(self, value: object, /) -> bool: ...

# The Q-functions of rlcontrol.gym are QFunction objects (over the action indices); the old
# name stays available.
GymQFunction = QFunction

@final
class ValueFunction:
    """A learned ``V̂(x) = φ(x)ᵀθ`` (actor-critic's critic)."""

    def __call__(self, states: _States) -> Union[_F64, float]:
        """``V̂(x)``, ``(N,)`` (a float for one state)."""
    @property
    def theta(self) -> _F64:
        """The parameters θ."""
    @property
    def dimension(self) -> int:
        """The state dimension ``D``."""
    def to_dict(self) -> Dict[str, Any]:
        """The basis and parameters as plain Python values."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class Policy:
    """A learned policy: greedy in a :class:`QFunction`, or an actor ``sat(φ(x)ᵀϑ)``."""

    def __call__(self, states: _States) -> Union[_F64, float]:
        """The applied action (an action value) in each state, ``(N,)`` (a float for one
        state); ``(N, D)`` (``(D,)`` for one state) for actions of ``D`` inputs (the robot
        arm); vectorized in Rust with the interpreter released."""
    def indices(self, states: _States) -> Union[_I64, int]:
        """A greedy policy's action indices, ``(N,)`` (an int for one state); an actor has
        none (:class:`InvalidInputError`)."""
    @property
    def kind(self) -> Literal["greedy", "actor"]:
        """Greedy in a Q-function, or an actor."""
    @property
    def dimension(self) -> int:
        """The state dimension ``D``."""
    @property
    def q(self) -> Optional[QFunction]:
        """The Q-function a greedy policy maximizes (None for an actor)."""
    def rollout(
        self,
        system: Union["System", FiniteMdp],
        initial: Optional[npt.ArrayLike] = None,
        steps: Optional[int] = None,
    ) -> Trajectory:
        """Simulates the policy on ``system`` (a ``FiniteMdp`` as the 1-D system of its state
        indices) from ``initial`` (default: the test state) for ``steps`` steps (default: the
        test trajectory's length; 100 for a FiniteMdp), stopping at a terminal state."""
    def to_dict(self) -> Dict[str, Any]:
        """Everything it holds as plain Python values."""
    def __eq__(self, value: object, /) -> bool: ...

@final
class LearningResult(_Result):
    """One seeded run of a tabular learner (``learn`` on a :class:`FiniteMdp`)."""

    q: _F64
    """The Q-table after the last trial, ``(S, A)``."""
    v: _F64
    """``V(x) = max_u Q(x, u)``, ``(S,)``."""
    policy: _I64
    """The greedy policy (ties to the first action), ``(S,)``."""
    returns: _F64
    """The discounted return of each trial from its initial state, ``(T,)``."""
    rewards: _F64
    """The sum of the rewards of each trial, ``(T,)``."""
    steps: _I64
    """The steps of each trial, ``(T,)``."""
    terminated: npt.NDArray[np.bool_]
    """Whether each trial ended in a terminal state."""
    truncated: npt.NDArray[np.bool_]
    """Whether each trial was cut by the step limit."""
    total_steps: int
    """Environment steps over all trials."""
    termination: _Termination
    """``iteration-limit`` (every trial ran) or ``stopped``."""
    seed: int
    """The master seed (the run uses ``derive_seed(seed, 0)``, as ``rlcontrol learn``)."""

    def __new__(cls, *fields: Any) -> "LearningResult":
        """A result from its fields, in order (what unpickling calls)."""
    def plot(self, **options: Any) -> Any:
        """The return of every trial and bars of ``V`` with the greedy actions (a matplotlib
        Figure; :func:`rlcontrol.plotting.plot_learning`)."""

@final
class LearningCurves(_Result):
    """Seeded runs of a tabular learner (``run_experiment`` on a :class:`FiniteMdp`)."""

    metrics: List[str]
    """The metrics of ``intervals``: ``q_error``, ``wrong_actions``, ``return``, ``steps``."""
    q_error: _F64
    """``‖Q − Q*‖∞`` after each trial of each run, ``(R, T)``."""
    wrong_actions: _F64
    """States with a non-optimal greedy action after each trial, ``(R, T)``."""
    returns: _F64
    """The discounted return of each trial, ``(R, T)``."""
    steps: _F64
    """The steps of each trial, ``(R, T)``."""
    intervals: _F64
    """Mean, lower and upper end of the 95% interval per metric and trial, ``(4, T, 3)``."""
    q: _F64
    """Each run's final Q-table, ``(R, S, A)``."""
    q_star: _F64
    """``Q*`` by Q-iteration, ``(S, A)``."""
    seeds: List[int]
    """Each run's seed, ``derive_seed(seed, i)``."""
    first_optimal: List[Optional[int]]
    """Per run: the first trial (from 1) with an optimal greedy policy."""
    optimal_from: List[Optional[int]]
    """Per run: the trial from which the policy stays optimal."""
    runs_optimal_at_end: int
    """Runs whose final greedy policy is optimal."""
    mean_curve_optimal_at: Optional[int]
    """The first trial at which the mean number of wrong actions is 0."""
    total_steps: int
    """Environment steps over all runs."""
    termination: _Termination
    """``iteration-limit`` or ``stopped``."""

    def __new__(cls, *fields: Any) -> "LearningCurves":
        """A result from its fields, in order (what unpickling calls)."""
    def plot(self, metric: str = "q_error", **options: Any) -> Any:
        """The mean of ``metric`` per trial with its 95% band (a matplotlib Figure)."""

@final
class ControlRun(_Result):
    """One run of an online learner on a continuous :class:`System`."""

    greedy_returns: _F64
    """The greedy (actor) policy's return from the test state after each trial, ``(T,)``."""
    trial_returns: _F64
    """The return of each exploring trial from its initial state, ``(T,)``."""
    steps: _I64
    """The steps of each trial, ``(T,)``."""
    final_return: float
    """The final policy's greedy (actor) return from the test state (after the last trial)."""
    within_at_end: bool
    """Whether the final return is within 5% (the experiment's margin) of the reference."""
    stays_within: bool
    """Whether the greedy return stays within the margin over the last 10% of the trials."""
    task: str
    """The system's task criterion, named with its thresholds (``settled near 0 (...)``)."""
    task_met: bool
    """Whether the final policy's trajectory from the test state meets the task criterion."""
    task_detail: str
    """What the task criterion measured on that trajectory (``ends at (0.10, 0.007)``)."""
    reached_at_trial: Optional[int]
    """Secondary: the first trial whose greedy return touched the 5% band (not a measure of
    the final policy, which may have left the band since)."""
    reached_at_step: Optional[int]
    """Secondary: the environment steps up to and including that trial."""
    mean_return: float
    """The final policy's mean return over the system's evaluation states."""
    trajectory: Trajectory
    """The final policy's trajectory from the test state."""
    q: Optional[QFunction]
    """The learned Q-function (None for actor-critic)."""
    policy: Policy
    """The learned policy: greedy in ``q``, or the actor."""
    critic: Optional[ValueFunction]
    """Actor-critic's critic (None for the Q-based learners)."""
    reference: float
    """The reference return from the test state."""
    seed: int
    """The run's seed."""
    settings: Dict[str, Any]
    """The experiment's settings as they ran: the library's preset of the system and learner
    with what was given on top (the dict an experiment file would hold)."""

    def __new__(cls, *fields: Any) -> "ControlRun":
        """A result from its fields, in order (what unpickling calls)."""
    def plot(self, **options: Any) -> Any:
        """The greedy return after every trial against the reference (a matplotlib Figure)."""

@final
class ControlCurves(_Result):
    """Seeded runs of an online learner on a continuous :class:`System`."""

    runs: List[ControlRun]
    """Every run, in run order."""
    greedy_returns: _F64
    """The greedy returns of every run, ``(R, T)``."""
    trial_returns: _F64
    """The trial returns of every run, ``(R, T)``."""
    intervals: _F64
    """Mean, lower, upper of the greedy (row 0) and trial (row 1) returns, ``(2, T, 3)``."""
    reference: float
    """The reference return from the test state."""
    final_return: float
    """The mean over the runs of the final policies' greedy returns from the test state."""
    final_return_interval: Tuple[float, float]
    """The 95% interval ``(lower, upper)`` of that mean."""
    fraction_within_at_end: float
    """The fraction of runs whose final return is within 5% of the reference."""
    fraction_staying_within: float
    """The fraction of runs within 5% over the last 10% of the trials."""
    task: str
    """The system's task criterion, named with its thresholds."""
    runs_meeting_task: int
    """The runs whose final policy meets the task criterion from the test state."""
    runs_reaching: int
    """Secondary: the runs whose greedy return touched the 5% band in some trial."""
    total_steps: int
    """Environment steps over all runs."""
    termination: _Termination
    """``iteration-limit`` or ``stopped``."""

    def __new__(cls, *fields: Any) -> "ControlCurves":
        """A result from its fields, in order (what unpickling calls)."""
    def plot(self, **options: Any) -> Any:
        """The mean greedy return per trial with its 95% band and the reference."""

class _Learner(_Settings):
    """What every learner has: ``learn`` (one seeded run) and ``run_experiment`` (seeded runs
    in parallel; run ``i`` from ``derive_seed(seed, i)``, as the CLI's ``--seed``)."""

    def learn(
        self,
        system: Union[FiniteMdp, "System"],
        trials: Optional[int] = None,
        *,
        max_steps: Optional[int] = None,
        seed: int = 0,
        approximator: Optional[_Approximator] = None,
        actions: Optional[_Actions] = None,
        reference: Optional[float] = None,
        observer: _TrialObserver = None,
    ) -> Any:
        """One run of ``trials`` trials (default 100): a :class:`LearningResult` on a
        ``FiniteMdp`` (trials cut after ``max_steps``, default 1000), a :class:`ControlRun` on
        a continuous ``System`` (a linear ``approximator`` over the discrete ``actions``;
        ``reference`` a known reference return). On a ``System`` everything not given — the
        keywords of the settings included — takes the library's preset of the system and
        learner (:func:`preset`), as ``rlcontrol learn`` does, so
        ``QLearning().learn(system, seed=s)`` is ``rlcontrol learn SYSTEM --algorithm
        approx-q-learning --seed s``; ``ControlRun.settings`` shows what ran. Runs with the
        interpreter released; Ctrl-C stops it."""
    def run_experiment(
        self,
        system: Union[FiniteMdp, "System"],
        trials: Optional[int] = None,
        *,
        runs: Optional[int] = None,
        max_steps: Optional[int] = None,
        seed: int = 0,
        approximator: Optional[_Approximator] = None,
        actions: Optional[_Actions] = None,
        reference: Optional[float] = None,
        observer: _TrialObserver = None,
    ) -> Any:
        """``runs`` seeded runs in parallel: :class:`LearningCurves` on a ``FiniteMdp``
        (default 30 runs), :class:`ControlCurves` on a ``System`` (default 10 runs)."""

@final
class QLearning(_Learner):
    """Q-learning (Alg. 5.1; approximate on continuous systems, Alg. 9.1):
    ``Q(x,u) += α [r + γ max_u' Q(x',u') − Q(x,u)]``."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        initial_q: float = 0.0,
    ) -> "QLearning":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule `α_k ∈ [0, 1]` (per-pair visits for `Visit`).

        ``exploration``: How actions are chosen.

        ``initial_q``: Initial value of `Q` in non-terminal states (tables; an approximator
          starts from its θ)."""

@final
class Sarsa(_Learner):
    """SARSA (Alg. 5.2; approximate, Alg. 9.2): ``Q(x,u) += α [r + γ Q(x',u') − Q(x,u)]``."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        initial_q: float = 0.0,
    ) -> "Sarsa":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule `α_k ∈ [0, 1]`.

        ``exploration``: How actions are chosen.

        ``initial_q``: Initial value of `Q` in non-terminal states (tables)."""

@final
class ExpectedSarsa(_Learner):
    """Expected SARSA: the target averages ``Q(x', ·)`` under the exploration policy (finite
    MDPs only)."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        initial_q: float = 0.0,
    ) -> "ExpectedSarsa":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule `α_k ∈ [0, 1]`.

        ``exploration``: How actions are chosen; the expectation is taken under this policy.

        ``initial_q``: Initial value of `Q` in non-terminal states (tables)."""

@final
class QLambda(_Learner):
    """Watkins' Q(λ) (Alg. 6.1; approximate, Alg. 10.1) with sparse eligibility traces."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        lambda_: float = 0.9,
        traces: Optional[Literal["replacing", "accumulating"]] = None,
        watkins_reset: Optional[bool] = None,
        trace_threshold: float = 1e-08,
        initial_q: float = 0.0,
    ) -> "QLambda":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule `α_k ∈ [0, 1]`.

        ``exploration``: How actions are chosen.

        ``lambda_``: Trace decay `λ ∈ [0, 1]`.

        ``traces``: Replacing or accumulating traces; `None`: the literature's choice for the
          function — replacing on a table (Alg. 6.1), accumulating with an approximator (Alg.
          10.1).

        ``watkins_reset``: Clear the traces after an exploratory action (Watkins); `None`: the
          literature's choice for the function — yes on a table (Alg. 6.1), no with an
          approximator (Alg. 10.1, whose trace `e ← γλe + φ(x,u)` is never cut).

        ``trace_threshold``: Traces below this (≥ 0) are dropped.

        ``initial_q``: Initial value of `Q` in non-terminal states (tables)."""

@final
class SarsaLambda(_Learner):
    """SARSA(λ) (Alg. 6.2) with sparse traces (finite MDPs only)."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        lambda_: float = 0.9,
        traces: Optional[Literal["replacing", "accumulating"]] = None,
        trace_threshold: float = 1e-08,
        initial_q: float = 0.0,
    ) -> "SarsaLambda":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule `α_k ∈ [0, 1]`.

        ``exploration``: How actions are chosen.

        ``lambda_``: Trace decay `λ ∈ [0, 1]`.

        ``traces``: Replacing or accumulating traces; `None`: replacing on a table, accumulating
          with an approximator.

        ``trace_threshold``: Traces below this (≥ 0) are dropped.

        ``initial_q``: Initial value of `Q` in non-terminal states (tables)."""

@final
class ExperienceReplay(_Learner):
    """Experience replay (Alg. 6.3; approximate, Alg. 10.2)."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        rule: Literal["q-learning", "sarsa"] = "q-learning",
        replays: int = 10,
        unit: Literal["samples", "trials"] = "samples",
        order: Literal["forward", "backward", "random", "recent"] = "backward",
        when: Literal["every-step", "trial-end"] = "every-step",
        capacity: int = 100000,
        half_life: float = 1000.0,
        replay_only: bool = False,
        initial_q: float = 0.0,
    ) -> "ExperienceReplay":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule (replayed updates use the current value without
          counting visits).

        ``exploration``: How actions are chosen.

        ``rule``: Q-learning or SARSA updates.

        ``replays``: `N`: samples or trials per replay.

        ``unit``: Samples or whole trials.

        ``order``: Forward, backward or random order.

        ``when``: After every step or at trial ends.

        ``capacity``: Most samples kept (≥ 1); the oldest is evicted first.

        ``half_life``: With the order `recent`: the age (in samples, > 0) at which a sample is
          half as likely to be replayed as the newest.

        ``replay_only``: Learn from replays only: the fresh sample is stored but not used for an
          update (`replays = 0` then learns nothing; tested).

        ``initial_q``: Initial value of `Q` in non-terminal states (tables)."""

@final
class DynaQ(_Learner):
    """Dyna-Q (Alg. 6.4): a learned model and ``planning_steps`` simulated updates per real
    step (finite MDPs only)."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        planning_steps: int = 10,
        model: Literal["deterministic", "stochastic"] = "deterministic",
        initial_q: float = 0.0,
    ) -> "DynaQ":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule (simulated updates use the current value without
          counting visits).

        ``exploration``: How actions are chosen.

        ``planning_steps``: `N`: simulated updates per real step.

        ``model``: Deterministic or stochastic model.

        ``initial_q``: Initial value of `Q` in non-terminal states."""

@final
class McPolicyIteration(_Learner):
    """Monte Carlo policy iteration (Alg. 4.1; finite MDPs only)."""

    def __new__(
        cls,
        *,
        trials_per_evaluation: int = 10,
        visits: Literal["first-visit", "every-visit"] = "first-visit",
        exploring_starts: bool = True,
        initial_policy: Optional[Sequence[int]] = None,
        keep_estimates: bool = False,
    ) -> "McPolicyIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``trials_per_evaluation``: `N_MC`: trials per policy evaluation (at least 1).

        ``visits``: First-visit or every-visit estimates.

        ``exploring_starts``: Whether the first action of every trial is uniformly random.

        ``initial_policy``: `h_0`, one action per state; `None` is action 0 everywhere.

        ``keep_estimates``: Keep the previous `Q` of the pairs not visited during an evaluation
          instead of setting it to 0 (`false`: Alg. 4.1 as written)."""

@final
class OptimisticMc(_Learner):
    """Optimistic Monte Carlo (Alg. 4.2; finite MDPs only)."""

    def __new__(
        cls,
        *,
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        visits: Literal["first-visit", "every-visit"] = "first-visit",
        exploring_starts: bool = False,
    ) -> "OptimisticMc":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``exploration``: How actions are chosen from `Q` (default ε-greedy with ε = 0.1).

        ``visits``: First-visit or every-visit estimates.

        ``exploring_starts``: Whether the first action of every trial is uniformly random."""

@final
class OnlineLspi(_Learner):
    """Online LSPI on continuous systems: LSTD-Q statistics per step, improvements every
    ``improvement_interval`` steps."""

    def __new__(
        cls,
        *,
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        improvement_interval: int = 100,
        ridge: float = 1e-06,
    ) -> "OnlineLspi":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``exploration``: How actions are chosen (ε-greedy with a decaying ε in the literature).

        ``improvement_interval``: `K`: steps between policy improvements.

        ``ridge``: Ridge term added to `A/n` (keeps early solves, with few samples, well posed)."""

@final
class ApproxDyna(_Learner):
    """Approximate Dyna-Q with a learned generalizing model (continuous systems only):
    approximate Q-learning (Alg. 9.1) on every real transition, then ``planning_steps``
    updates on transitions predicted by a local-linear-regression or linear model."""

    def __new__(
        cls,
        *,
        alpha: _Schedule = {"kind": "constant", "value": 0.1},
        exploration: _Exploration = {"kind": "epsilon-greedy", "epsilon": {"kind": "constant", "value": 0.1}, "random_ties": False},
        planning_steps: int = 10,
        model: Literal["llr", "linear"] = "llr",
        neighbours: int = 5,
        planning_actions: Literal["uniform", "taken"] = "uniform",
    ) -> "ApproxDyna":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha``: Learning-rate schedule (simulated updates use the current value without
          counting visits).

        ``exploration``: How actions are chosen.

        ``planning_steps``: `N`: simulated updates per real step (0: approximate Q-learning).

        ``model``: The learned model: local linear regression (`llr`) or per-action linear least
          squares (`linear`).

        ``neighbours``: K: nearest stored samples of each local fit of the `llr` model (at least
          1).

        ``planning_actions``: The action of a simulated update: uniform over all actions, or the
          one taken there."""

@final
class ActorCritic(_Learner):
    """Actor-critic (Alg. 9.3) on continuous systems, with continuous actions."""

    def __new__(
        cls,
        *,
        alpha_actor: _Schedule = {"kind": "constant", "value": 0.01},
        alpha_critic: _Schedule = {"kind": "constant", "value": 0.2},
        sigma: _Schedule = {"kind": "constant", "value": 1.0},
        action_low: float = -1.0,
        action_high: float = 1.0,
        clip_actor_output: bool = False,
        initial_actor: Optional[Sequence[float]] = None,
        initial_critic: Optional[Sequence[float]] = None,
        lambda_: Optional[float] = None,
    ) -> "ActorCritic":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``alpha_actor``: Actor learning rate `α_A ≥ 0` of `ϑ ← ϑ + α_A φ_A(x) [u − ĥ(x)] δ`.

        ``alpha_critic``: Critic learning rate `α_C ≥ 0` of `θ ← θ + α_C φ_C(x) δ`.

        ``sigma``: Standard deviation `σ_k ≥ 0` of the exploration `Δu ~ N(0, σ_k)` (action
          units); `σ = 0` applies the greedy action `sat(ĥ(x))` and draws no random number.

        ``action_low``: Lower bound of the applied action (the system's, e.g. `−max_voltage`).

        ``action_high``: Upper bound of the applied action (the system's, e.g. `max_voltage`).

        ``clip_actor_output``: Use the saturated actor output in the actor update, `[u −
          sat(ĥ(x))]`, instead of `[u − ĥ(x)]` (off by default: the notes' rule). With the
          notes' rule an actor output far beyond the bounds makes `u − ĥ` grow with `ĥ` and can
          run away; with this option the term is bounded by the action range.

        ``initial_actor``: Initial actor parameters `ϑ_0` (one per actor feature); zeros when
          absent.

        ``initial_critic``: Initial critic parameters `θ_0` (one per critic feature); zeros when
          absent.

        ``lambda_``: Eligibility traces with decay `λ ∈ [0, 1]` for actor and critic; `None`:
          none (Alg. 9.3). The critic's `e_C ← γλ e_C + φ_C(x)`, `θ += α_C δ e_C`, the actor's
          `e_A ← γλ e_A + φ_A(x) [u − ĥ(x)]`, `ϑ += α_A δ e_A`, both cleared at the end of a
          trial (`λ = 0` is Alg. 9.3; tested)."""

@final
class LoggedLearningResult(_Result):
    """What :func:`learn_from_transitions` returns."""

    q: _F64
    """The Q-table after the log, ``(S, A)``."""
    v: _F64
    """``V(x) = max_u Q(x, u)``, ``(S,)``."""
    policy: _I64
    """The greedy policy, ``(S,)``."""
    transitions: int
    """The transitions fed."""

    def __new__(cls, q: _F64, v: _F64, policy: _I64, transitions: int) -> "LoggedLearningResult":
        """A result from its fields, in order (what unpickling calls)."""

def learn_from_transitions(
    states: npt.ArrayLike,
    actions: npt.ArrayLike,
    rewards: npt.ArrayLike,
    next_states: npt.ArrayLike,
    terminal: npt.ArrayLike,
    *,
    alpha: float,
    gamma: float,
    rule: Literal["q-learning", "sarsa", "expected-sarsa", "q-lambda", "sarsa-lambda"] = "q-learning",
    lambda_: float = 0.0,
    epsilon: float = 0.0,
    episode_end: Optional[npt.ArrayLike] = None,
    next_actions: Optional[npt.ArrayLike] = None,
    num_states: Optional[int] = None,
    num_actions: Optional[int] = None,
) -> LoggedLearningResult:
    """Feeds logged transitions of a finite MDP once through a TD rule from ``Q = 0`` (what
    ``rlcontrol learn --transitions`` does with a file). ``episode_end`` defaults to
    ``terminal``; ``next_actions`` (-1 where not recorded) defaults to the next row's action
    within the episode; the counts default to one more than the largest index."""

def mean_interval(values: npt.ArrayLike) -> _F64:
    """The mean and 95% confidence interval across runs (the library's, as the CLI draws
    them): ``(R, T)`` gives ``(T, 3)`` (mean, lower, upper per column), ``(R,)`` gives
    ``(3,)``. No run (``R = 0``) or a value that is not finite raises
    ``InvalidInputError``."""

@final
class Samples:
    """Transition samples ``(x_i, u_i, r_i, x'_i, terminal_i)`` with the values of the
    discrete actions; pickles and compares by contents."""

    def __new__(
        cls,
        states: npt.ArrayLike,
        actions: npt.ArrayLike,
        rewards: npt.ArrayLike,
        next_states: npt.ArrayLike,
        terminal: npt.ArrayLike,
        action_values: Optional[_Actions] = None,
    ) -> "Samples":
        """Samples from arrays: ``actions`` as indices (integers) or action values (floats,
        each one of ``action_values``; rows ``(N, D)`` for actions of ``D`` inputs);
        ``action_values`` (numbers, or rows of numbers for a system of several inputs) default
        to ``0 … M−1``. Bad shapes, non-finite numbers and actions out of range raise
        :class:`InvalidInputError`."""
    @staticmethod
    def read(path: _Path, action_values: Sequence[float]) -> "Samples":
        """Reads a ``.csv`` or ``.npz`` samples file of the library (scalar actions only:
        rows of several inputs raise :class:`InvalidInputError`)."""
    def write(self, path: _Path, overwrite: bool = False) -> None:
        """Writes a ``.csv`` or ``.npz`` samples file, atomically; an existing file is replaced
        only with ``overwrite`` (else :class:`FileError`). Samples of a system of several
        inputs (the robot arm) have no file format: :class:`InvalidInputError`."""
    @property
    def states(self) -> _F64:
        """``x_i``, ``(N, D)``."""
    @property
    def actions(self) -> _I64:
        """The action indices ``u_i``, ``(N,)``."""
    @property
    def rewards(self) -> _F64:
        """``r_i``, ``(N,)``."""
    @property
    def next_states(self) -> _F64:
        """``x'_i``, ``(N, D)``."""
    @property
    def terminal(self) -> npt.NDArray[np.bool_]:
        """Whether each ``x'_i`` is terminal, ``(N,)``."""
    @property
    def action_values(self) -> _F64:
        """The values of the discrete actions, ``(M,)``; ``(M, D)`` for ``D`` inputs."""
    @property
    def dimension(self) -> int:
        """The state dimension ``D``."""
    def __len__(self) -> int: ...
    def to_dict(self) -> Dict[str, Any]:
        """The arrays as a dict."""
    def __eq__(self, value: object, /) -> bool: ...

def collect_samples(
    system: Union["System", FiniteMdp],
    n: int,
    *,
    seed: int = 0,
    actions: Optional[_Actions] = None,
    trajectory_length: Optional[int] = None,
) -> Samples:
    """``n`` samples uniform over the state box × the discrete ``actions`` (default: the
    system's), or with ``trajectory_length`` ``n`` trajectories of the uniformly random
    policy. The default seed 0 is the library's (``rlcontrol fit --seed``)."""

@final
class FitResult(_Result):
    """What the offline methods return."""

    q: QFunction
    """The fitted Q-function."""
    policy: Policy
    """Its greedy policy."""
    algorithm: str
    """``fuzzy-q-iteration``, ``fitted-q-iteration``, ``lspi``, ``lstd-q``,
    ``approximate-policy-iteration``, ``fitted-policy-evaluation`` or ``cross-entropy``."""
    iterations: int
    """Iterations (fits, policy evaluations, sweeps) performed."""
    residuals: _F64
    """The residual of each iteration (change of θ or of the targets; the spread of the
    sampling distribution for cross-entropy policy search)."""
    termination: _Termination
    """How the method ended."""
    period: Optional[int]
    """The period of an oscillation."""
    amplitude: Optional[float]
    """The amplitude of an oscillation."""
    ridge: Optional[float]
    """The ridge term used (LSPI, LSTD-Q)."""
    parameters: Optional[int]
    """The number of parameters of a linear approximator (``N (2D + 1)`` of an RBF policy)."""
    policy_changes: _I64
    """Samples whose greedy next action changed, per iteration (LSPI, API)."""
    evaluation_sweeps: _I64
    """Fitted sweeps of each policy evaluation (API)."""
    samples: int
    """The number of samples (0 for fuzzy Q-iteration)."""

    def __new__(cls, *fields: Any) -> "FitResult":
        """A result from its fields, in order (what unpickling calls)."""
    def plot(self, system: Any = None, *, bounds: _Bounds = None, resolution: int = 101, **options: Any) -> Any:
        """Heat maps of the greedy policy and of ``V`` over the 2-D state box (bars for a
        finite state set); a matplotlib Figure."""
    def rollout(self, system: Any, initial: Optional[npt.ArrayLike] = None, steps: Optional[int] = None) -> Trajectory:
        """``policy.rollout(system, initial, steps)``."""

class _SampleMethod(_Settings):
    """What the sample-based methods share."""

    def fit(
        self,
        samples: Union[Samples, Tuple[npt.ArrayLike, ...]],
        *,
        approximator: Optional[_Approximator] = None,
        actions: Optional[_Actions] = None,
        system: Union["System", FiniteMdp, None] = None,
        gamma: Optional[float] = None,
        bounds: _Bounds = None,
        observer: _Observer = None,
    ) -> FitResult:
        """Fits ``approximator`` to ``samples`` (a :class:`Samples`, or the arrays ``(x, u, r,
        x_next, terminal)`` with ``actions`` the action values when ``u`` holds values). γ
        and the state box come from ``system``, or ``gamma`` and ``bounds=(low, high)``
        (default: the samples' box). ``observer(iteration, residual)`` may stop the fit;
        Ctrl-C stops it cleanly."""

@final
class FittedQIteration(_SampleMethod):
    """Fitted Q-iteration (Alg. 8.2) with any regressor (default LLR, K = 10); stops on
    convergence or a limit cycle (``oscillating``)."""

    def __new__(
        cls,
        *,
        tolerance: float = 0.001,
        max_iterations: int = 500,
        oscillation_window: int = 10,
        smoother_shortcut: bool = True,
    ) -> "FittedQIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε` (≥ 0) on the change of the targets.

        ``max_iterations``: Iteration limit (≥ 1).

        ``oscillation_window``: How many earlier iterations are compared to detect a limit cycle
          (0: none).

        ``smoother_shortcut``: With a regressor linear in its targets (LLR), iterate on
          precomputed smoother weights, `q_i ← r_i + γ max_u' Σ_k w_k q_{i_k}` (each sum clipped
          to the range of its `q_{i_k}` with LLR's safeguard), instead of refitting: the same
          iterates up to rounding, much faster."""

@final
class Lspi(_SampleMethod):
    """Least-squares policy iteration (Alg. 8.4) with a linear basis (default: the system's
    RBFs, 15 × 9 on the DC motor). ``fit(..., system=...)`` without ``ridge`` uses the
    system's ridge: 1e-6 on the double integrator, 0 elsewhere."""

    def __new__(
        cls,
        *,
        ridge: float = 0.0,
        tolerance: float = 1e-06,
        max_iterations: int = 100,
        initial_policy: Union[int, Literal["greedy"]] = 0,
    ) -> "Lspi":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``ridge``: Ridge term (≥ 0) added to `A/n_s` (0 for none; reported in the result).

        ``tolerance``: `ε` (≥ 0): stop when `‖θ_{k+1} − θ_k‖∞ ≤ ε`.

        ``max_iterations``: Iteration limit (≥ 1).

        ``initial_policy``: `h_0`: an action index (the constant policy; the literature starts
          at an end of the action range) or `"greedy"` (greedy in the initial θ);
          `initial_action` is accepted as its name in files."""

@final
class ApproximatePolicyIteration(_SampleMethod):
    """Approximate policy iteration with fitted policy evaluation (Alg. 8.3); its residuals
    are the changed next actions per policy."""

    def __new__(
        cls,
        *,
        tolerance: float = 0.001,
        max_sweeps: int = 500,
        max_iterations: int = 50,
        initial_action: int = 0,
    ) -> "ApproximatePolicyIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε` (≥ 0) of each fitted policy evaluation.

        ``max_sweeps``: Fitted sweeps per evaluation, at most (≥ 1).

        ``max_iterations``: Policy improvements, at most (≥ 1).

        ``initial_action``: The action of the constant initial policy `h_0`."""

@final
class FittedPolicyEvaluation(_Settings):
    """Fitted policy evaluation: ``q_i = r_i + γ Q̂(x'_i, h(x'_i))``, refitted until the
    targets settle."""

    def __new__(
        cls,
        *,
        tolerance: float = 0.001,
        max_sweeps: int = 500,
    ) -> "FittedPolicyEvaluation":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε` (≥ 0) on the change of the targets.

        ``max_sweeps``: Fitted sweeps, at most (≥ 1)."""
    def evaluate(
        self,
        samples: Union[Samples, Tuple[npt.ArrayLike, ...]],
        policy: Union[int, Policy, npt.ArrayLike],
        *,
        approximator: Optional[_Approximator] = None,
        actions: Optional[_Actions] = None,
        system: Union["System", FiniteMdp, None] = None,
        gamma: Optional[float] = None,
        bounds: _Bounds = None,
        observer: _Observer = None,
    ) -> FitResult:
        """Evaluates ``policy`` (an action index everywhere, a greedy :class:`Policy`, or
        ``h(x'_i)`` of every sample) as ``_SampleMethod.fit`` fits."""

@final
class LstdQ(_Settings):
    """LSTD-Q: the linear ``Q̂^h`` solving ``(A/n_s + ridge·I) θ = b/n_s``."""

    def __new__(
        cls,
        *,
        ridge: float = 0.0,
    ) -> "LstdQ":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``ridge``: The ridge term (≥ 0)."""
    def evaluate(
        self,
        samples: Union[Samples, Tuple[npt.ArrayLike, ...]],
        policy: Union[int, Policy, npt.ArrayLike],
        *,
        approximator: Optional[_Approximator] = None,
        actions: Optional[_Actions] = None,
        system: Union["System", FiniteMdp, None] = None,
        gamma: Optional[float] = None,
        bounds: _Bounds = None,
    ) -> FitResult:
        """Evaluates ``policy`` with a linear basis (default 15 × 9 RBFs); a singular system
        raises :class:`SingularError`."""

@final
class CrossEntropyPolicySearch(_Settings):
    """Cross-entropy policy search with adaptive basis functions (Buşoniu, Babuška, De Schutter
    & Ernst 2010, *Reinforcement Learning and Dynamic Programming Using Function
    Approximators*, ch. 6): the policy is ``rbfs`` Gaussian RBFs, each with a centre, a width
    and a discrete action, ``h(x)`` the action of the most active one. Every iteration draws
    ``population`` policies, scores them by their discounted returns from the initial states,
    refits the sampling distribution to the best ``⌈elite_fraction · population⌉`` and smooths
    it with ``smoothing``, until the score threshold stays within ``tolerance`` over
    ``patience`` iterations or after ``max_iterations``."""

    rbfs: int
    """Number of RBFs ``N`` (≥ 1; default 9)."""
    population: Optional[int]
    """Policies drawn per iteration ``N_CE`` (None: ``10 · N (2D + 1)``)."""
    elite_fraction: float
    """Elite fraction ``ρ_CE ∈ (0, 1]`` (default 0.05)."""
    smoothing: float
    """Smoothing ``α_CE ∈ (0, 1]`` (default 0.7)."""
    max_iterations: int
    """Iteration limit ``τ_max`` (≥ 1; default 100)."""
    patience: int
    """``d_CE`` (≥ 1; default 5): iterations over which the score threshold must settle."""
    tolerance: float
    """``ε_CE`` (≥ 0; default 0.001): the tolerance on changes of the score threshold."""
    seed: int
    """Master seed of the draws (and of the rollouts of a stochastic system)."""
    steps: Optional[int]
    """Steps ``K`` of each scoring rollout (None: the horizon of ``return_accuracy``)."""
    return_accuracy: float
    """``ε_MC > 0`` of the horizon formula (default 0.01)."""
    monte_carlo_runs: int
    """Rollouts ``N_MC`` per initial state on a stochastic system (default 1)."""
    initial_states: List[List[float]]
    """The representative initial states ``X0`` (empty: the system's test state)."""
    weights: List[float]
    """Their weights ``w(x0)`` (empty: equal)."""
    parallelism: _Parallelism
    """Rayon or one thread (the results are the same)."""

    def __new__(
        cls,
        *,
        rbfs: int = 9,
        population: Optional[int] = None,
        elite_fraction: float = 0.05,
        smoothing: float = 0.7,
        max_iterations: int = 100,
        patience: int = 5,
        tolerance: float = 0.001,
        seed: int = 0,
        steps: Optional[int] = None,
        return_accuracy: float = 0.01,
        monte_carlo_runs: int = 1,
        initial_states: Sequence[Sequence[float]] = [],
        weights: Sequence[float] = [],
        parallelism: _Parallelism = "rayon",
    ) -> "CrossEntropyPolicySearch":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``rbfs``: Number of RBFs `N` (≥ 1).

        ``population``: Policies drawn per iteration `N_CE` (≥ 1); `None`: `10 · N (2D + 1)`.

        ``elite_fraction``: Elite fraction `ρ_CE ∈ (0, 1]`.

        ``smoothing``: Smoothing `α_CE ∈ (0, 1]`.

        ``max_iterations``: Iteration limit `τ_max` (≥ 1).

        ``patience``: `d_CE` (≥ 1): stop when `λ_τ` has stayed within `ε_CE` of itself over this
          many consecutive iterations (1: at the first iteration).

        ``tolerance``: `ε_CE` (≥ 0): the tolerance on changes of the score threshold `λ_τ`.

        ``seed``: Master seed of the draws (and of the rollouts of a stochastic system); the
          results are bit-identical for any thread count.

        ``steps``: Steps `K` of each scoring rollout; `None`: the horizon formula with
          `return_accuracy`.

        ``return_accuracy``: `ε_MC > 0` of the horizon formula.

        ``monte_carlo_runs``: Rollouts `N_MC` (≥ 1) per initial state on a stochastic system
          (one on a deterministic system).

        ``initial_states``: The representative initial states `X0`; empty: the system's test
          state.

        ``weights``: Their weights `w(x0)` (finite, ≥ 0, not all 0); empty: `1/|X0|` each.

        ``parallelism``: Rayon or one thread (the results are the same)."""
    def solve(
        self,
        system: "System",
        *,
        actions: Optional[_Actions] = None,
        initial_states: Optional[Sequence[Sequence[float]]] = None,
        observer: _Observer = None,
    ) -> FitResult:
        """Searches on a continuous ``System`` with the discrete ``actions`` (default the
        system's), scoring from ``initial_states`` (default: the settings', else the test
        state); the result's ``q`` is the best RBF policy (kind ``rbf-policy``) and its
        residuals the spread of the sampling distribution; ``observer(iteration, spread)``
        may stop the search."""

@final
class FuzzyQIteration(_Settings):
    """Fuzzy Q-iteration (Alg. 8.1) on a system's model with an interpolating basis."""

    def __new__(
        cls,
        *,
        tolerance: float = 1e-06,
        max_iterations: int = 10000,
        stopping: Literal["residual", "distance-to-optimum"] = "residual",
        parallelism: _Parallelism = "rayon",
    ) -> "FuzzyQIteration":
        """Settings from keywords with the library's defaults (written by
        python/tools/stubgen.py from the settings struct); an unknown keyword or a bad value
        raises :class:`InvalidInputError` naming it.

        ``tolerance``: `ε_QI` (≥ 0).

        ``max_iterations``: Iteration limit (≥ 1).

        ``stopping``: Compare the tolerance with the residual or with the guaranteed distance to
          the fixed point, `γ/(1−γ)` times the residual.

        ``parallelism``: Rayon or one thread (the results are the same)."""
    def solve(
        self,
        system: Union["System", FiniteMdp],
        *,
        actions: Optional[_Actions] = None,
        approximator: Optional[_Approximator] = None,
        observer: _Observer = None,
    ) -> FitResult:
        """Runs on the model of a continuous ``System`` (discrete ``actions``, default the
        system's; triangular basis, default 41 × 21 centres) or of a deterministic
        ``FiniteMdp`` (one-hot features: its Q-iteration)."""
