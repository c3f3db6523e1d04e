"""Per-task seeds from one study seed (``numpy.random.SeedSequence.spawn``).

A study that draws random numbers gives each task its own seed, derived from the
study seed by :meth:`numpy.random.SeedSequence.spawn`, so a task's draws depend only
on (study seed, task index): never on the number of workers, on which worker runs
the task, or on the order in which tasks complete.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["task_seeds"]


def task_seeds(seed: int, n: int) -> list[int]:
    """``n`` independent 64-bit seeds spawned from ``SeedSequence(seed)``.

    Parameters
    ----------
    seed : int
        The study seed, >= 0.
    n : int
        Number of tasks, >= 0.

    Returns
    -------
    list of int
        ``task_seeds(seed, n)[i]`` is the first 64-bit word of the state of
        ``SeedSequence(seed).spawn(n)[i]``; it is also the first ``i + 1`` entries of
        ``task_seeds(seed, m)`` for any ``m > i`` (spawning is prefix-stable), so a
        study can grow without changing the seeds of its first tasks. Feed one to
        ``numpy.random.default_rng``.

    Raises
    ------
    ParameterError
        Negative or non-integer ``seed`` or ``n``.

    Examples
    --------
    >>> a = task_seeds(7, 3)
    >>> a == task_seeds(7, 5)[:3] and len(set(a)) == 3
    True
    """
    for name, v in (("seed", seed), ("n", n)):
        if not isinstance(v, int | np.integer) or isinstance(v, bool) or v < 0:
            raise ParameterError(f"{name} must be an integer >= 0, got {v!r}")
    children = np.random.SeedSequence(int(seed)).spawn(int(n))
    return [int(c.generate_state(1, dtype=np.uint64)[0]) for c in children]
