"""Exact leg stiffness for many touchdowns at once: the compiled search of :mod:`slip_model.stance_compiled`
run in parallel over array elements (numba ``prange``).

Why: sweeps, the stiffness study and the table build need thousands of exact solves; one Python call per
solve would cost more than the solve itself.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike, NDArray

from slip_model import stance_compiled
from slip_model.stance import StiffnessCriterion, check_search_budget, stiffness_criterion
from slip_model.touchdown import validate_touchdown

#: ``status`` values of :class:`BatchStiffness`, by code.
STATUS_NAMES = {
    stance_compiled.CONVERGED: "converged",
    stance_compiled.NO_SOLUTION: "no_solution",
    stance_compiled.OUT_OF_RANGE: "out_of_range",
    stance_compiled.NOT_CONVERGED: "not_converged",
}


@dataclasses.dataclass(frozen=True)
class BatchStiffness:
    """Result of :func:`numerical_stiffness_batch`, arrays of the broadcast input shape.

    Attributes:
        stiffness: N/m; NaN where the search did not converge (see ``status``).
        status: int codes, :data:`STATUS_NAMES` (0 converged, 1 no stance solution: the bracket closed
            without a sign change, 2 no solution in the searched stiffness range, 3 iteration budget spent).
        iterations: updates of k taken per element.
    """

    stiffness: NDArray[np.float64]
    status: NDArray[np.int64]
    iterations: NDArray[np.int64]

    @property
    def converged(self) -> NDArray[np.bool_]:
        """True where a stiffness was found."""
        return self.status == stance_compiled.CONVERGED


def numerical_stiffness_batch(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: ArrayLike = 9.81,
    criterion: str = "time",
    initial: ArrayLike | None = None,
    rtol: float = 1e-10,
    max_iterations: int = 100,
) -> BatchStiffness:
    """:func:`slip_model.stance.numerical_stiffness` (compiled method) element by element, in parallel.

    Args:
        mass: point mass m in kg (this and the next five broadcast together).
        leg_length: rest length L0 in m.
        touchdown_angle: theta0 in rad.
        forward_speed: u in m/s.
        vertical_speed: vy0 in m/s, <= 0.
        gravity: m/s^2.
        criterion: ``"time"`` or ``"symmetric"``.
        initial: starting stiffness in N/m (broadcast; NaN or None: TMM, or HMM where TMM has no root).
        rtol: tolerance on the relative residual, in (0, 0.1).
        max_iterations: updates of k per element, in [1, 1000].

    Returns:
        A :class:`BatchStiffness`: failures are NaN with a status code, never raised per element.

    Raises:
        ValueError: naming a bad argument.
    """
    criterion = stiffness_criterion(criterion)
    check_search_budget(rtol, max_iterations)
    td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    shape = td.mass.shape
    if initial is None:
        w_init = np.full(shape, np.nan)
    else:
        try:
            initial_array = np.broadcast_to(np.asarray(initial, dtype=float), shape)
        except ValueError as exc:
            raise ValueError(f"initial does not broadcast with the touchdown shape {shape}") from exc
        if np.any(initial_array <= 0) or np.any(np.isinf(initial_array)):
            raise ValueError("initial must be > 0 N/m and finite (NaN: the default estimate)")
        w_init = initial_array / td.mass
    code = stance_compiled.TIME if criterion is StiffnessCriterion.TIME else stance_compiled.SYMMETRIC
    flat = [np.ascontiguousarray(a, dtype=float).ravel() for a in (w_init, *td[1:])]
    status, w, iterations = stance_compiled.solve_batch_kernel(code, *flat, float(rtol), max_iterations)
    stiffness = np.where(status == stance_compiled.CONVERGED, w * td.mass.ravel(), np.nan)
    return BatchStiffness(stiffness.reshape(shape), status.reshape(shape), iterations.reshape(shape))
