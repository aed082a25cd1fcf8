"""A drop-in for pymdptoolbox (``mdptoolbox``), solved by rlcontrol's Rust library.

Change one import and existing code runs unchanged, with the same answers::

    import rlcontrol.mdptoolbox as mdptoolbox   # instead of: import mdptoolbox
    import rlcontrol.mdptoolbox.example

    P, R = mdptoolbox.example.forest(S=10000, is_sparse=True)
    vi = mdptoolbox.mdp.ValueIteration(P, R, 0.96)
    vi.run()
    vi.V, vi.policy, vi.iter, vi.time

The modules are pymdptoolbox's: :mod:`~rlcontrol.mdptoolbox.mdp` (the solvers, with
pymdptoolbox's arguments, defaults, stopping rules and attributes),
:mod:`~rlcontrol.mdptoolbox.example` (``forest``, ``rand``, ``small``),
:mod:`~rlcontrol.mdptoolbox.util` (``check`` and its helpers) and
:mod:`~rlcontrol.mdptoolbox.error` (the exception classes, also ``rlcontrol.Error``\\ s).
``V`` agrees with pymdptoolbox's to rounding (the sums run in another order), and the
policies and iteration counts are the same. The differences, all listed in the README: ``LP``
uses SciPy's HiGHS instead of cvxopt (and is also available as ``_LP``); argument errors are
:class:`~rlcontrol.mdptoolbox.error.ArgumentError` (an ``AssertionError`` and a
``ValueError``) instead of bare ``AssertionError``; ``γ = 1`` warns with ``warnings`` instead
of printing; verbose output is printed once the run has finished.
"""

from . import error, example, mdp, util

__all__ = ["error", "example", "mdp", "util"]
