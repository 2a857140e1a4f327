"""Tabulated exact leg stiffness: a 3-D table of the compiled solver, interpolated.

The SLIP stance in units of ``L0`` and ``L0/u`` depends only on three dimensionless groups: the
touchdown angle ``theta0``, ``s = sqrt(g L0) / u`` and ``c = -vy0 / sqrt(g L0)``; the stiffness enters
as ``kappa = k L0^2 / (m u^2)``. So one table covers every mass, leg length and gravity. It stores
``q = log(K / K_HMM)`` (``K_HMM = m (pi u / (2 L0 sin theta0))^2``) on a grid uniform in ``theta0``,
``log s`` and ``log c``: geometric spacing towards the corner ``vy0 -> 0``, ``u -> infinity`` where
``K_time`` falls towards 0 (a gravity-free stance at constant speed lasts ``Ts0`` for any soft leg).

Interpolation is tricubic (4-point Lagrange per axis) where all 64 stencil nodes have a solution, and
trilinear where only the cell's 8 corners do. Where any corner of the cell has no solution (the
feasibility boundary, stored as a mask per criterion), or the groups fall outside the table, the result
is NaN and the reason is reported (:func:`table_stiffness` with ``return_reason=True``), never a number.

The table ships as ``slip_model/data/stiffness_table.npz`` with its grid and a SHA-256 content hash that
is checked at load; :func:`build_table` (``slip-bench build-table``) rebuilds it from
:func:`slip_model.stance_batch.numerical_stiffness_batch`.

Declared domain (what the shipped grid covers, with a small margin): u 1-15 m/s, theta0 10-35 deg,
vy0 -3..-0.25 m/s, L0 0.3-1.5 m, g 1.62-9.81 m/s^2 (Moon, Mars, Earth); any mass (k scales with m).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from pathlib import Path
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from slip_model import closed_form_kernels
from slip_model.closed_form_kernels import hmm_kernel
from slip_model.numba_cache import drop_stale_cache
from slip_model.stance import StiffnessCriterion, stiffness_criterion
from slip_model.touchdown import fast_scalar_touchdown, validate_touchdown

DEFAULT_TABLE_PATH = Path(__file__).resolve().parent / "data" / "stiffness_table.npz"
TABLE_FORMAT_VERSION = 1

#: The declared domain the default grid is built for (SI units; angle in degrees).
DOMAIN = {
    "forward_speed_m_per_s": (1.0, 15.0),
    "touchdown_angle_deg": (10.0, 35.0),
    "vertical_speed_m_per_s": (-3.0, -0.25),
    "mass_kg": (1.0, 100.0),
    "leg_length_m": (0.3, 1.5),
    "gravity_m_per_s2": (1.62, 9.81),
}
#: Relative margin added on each side of the ``s`` and ``c`` ranges implied by :data:`DOMAIN`.
_MARGIN = 0.03
#: Default grid: nodes along theta0, log s, log c.
DEFAULT_SHAPE = (30, 128, 48)

#: Reasons reported with ``return_reason=True``, by code.
REASONS = ("ok", "no_solution", "outside_table", "unresolved")
OK, NO_SOLUTION, OUTSIDE_TABLE, UNRESOLVED = 0, 1, 2, 3
#: Largest |second difference| of q along an axis at a trusted node: beyond it the solution jumps
#: between branches (near the feasibility boundary the symmetric criterion can have several roots) and
#: no interpolation is within 1 %.
SMOOTHNESS_TOLERANCE = 0.05


class Grid(NamedTuple):
    """Uniform axes of the table: ``theta0`` in rad, ``log s``, ``log c`` (natural logs); node counts.

    Attributes:
        theta_range: ``(low, high)`` of ``theta0``, rad.
        log_s_range: ``(low, high)`` of ``log s``.
        log_c_range: ``(low, high)`` of ``log c``.
        shape: nodes along ``theta0``, ``log s``, ``log c``.
    """

    theta_range: tuple[float, float]
    log_s_range: tuple[float, float]
    log_c_range: tuple[float, float]
    shape: tuple[int, int, int]

    def axes(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """The node coordinates along each axis."""
        ranges = (self.theta_range, self.log_s_range, self.log_c_range)
        return tuple(np.linspace(low, high, n) for (low, high), n in zip(ranges, self.shape, strict=True))


def default_grid(shape: tuple[int, int, int] = DEFAULT_SHAPE) -> Grid:
    """The grid covering :data:`DOMAIN`, with a small margin on the ``s`` and ``c`` axes."""
    u_low, u_high = DOMAIN["forward_speed_m_per_s"]
    L_low, L_high = DOMAIN["leg_length_m"]
    g_low, g_high = DOMAIN["gravity_m_per_s2"]
    v_low, v_high = (abs(v) for v in DOMAIN["vertical_speed_m_per_s"])  # 3.0, 0.25
    root_low, root_high = math.sqrt(g_low * L_low), math.sqrt(g_high * L_high)
    s_range = (root_low / u_high / (1 + _MARGIN), root_high / u_low * (1 + _MARGIN))
    c_range = (v_high / root_high / (1 + _MARGIN), v_low / root_low * (1 + _MARGIN))
    theta = tuple(math.radians(d) for d in DOMAIN["touchdown_angle_deg"])
    theta_range = (theta[0] - 1e-9, theta[1] + 1e-9)  # the declared ends are inside, not on a rounding edge
    return Grid(theta_range, tuple(math.log(v) for v in s_range), tuple(math.log(v) for v in c_range), shape)


def _dimensionless_nodes(grid: Grid) -> tuple[NDArray[np.float64], ...]:
    theta, log_s, log_c = np.meshgrid(*grid.axes(), indexing="ij")
    s, c = np.exp(log_s), np.exp(log_c)
    # L0 = 1 m, u = 1 m/s: g = s^2 and vy0 = -c s; the solved k/m is then kappa.
    return theta, s * s, -c * s


def _log_hmm_ratio(kappa: NDArray[np.float64], theta: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.log(kappa) - 2.0 * np.log(np.pi / (2.0 * np.sin(theta)))


def _content_hash(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(name.encode())
        digest.update(str(array.dtype).encode())
        digest.update(str(array.shape).encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def build_table(
    path: str | Path = DEFAULT_TABLE_PATH,
    *,
    shape: tuple[int, int, int] = DEFAULT_SHAPE,
    rtol: float = 1e-10,
) -> Path:
    """Solve both criteria at every grid node with the compiled solver and write the table (npz).

    Args:
        path: output file (default: the package data file).
        shape: nodes along ``theta0``, ``log s``, ``log c``.
        rtol: residual tolerance of each solve.

    Returns:
        The path written (a function, so that the shipped table is reproducible from the solver alone).
    """
    from slip_model.stance_batch import numerical_stiffness_batch  # local: only the build needs the solver

    grid = default_grid(tuple(int(n) for n in shape))
    theta, gravity, vertical = _dimensionless_nodes(grid)
    arrays: dict[str, np.ndarray] = {}
    for criterion in StiffnessCriterion:
        batch = numerical_stiffness_batch(
            1.0, 1.0, theta, 1.0, vertical, gravity=gravity, criterion=criterion.value, rtol=rtol, max_iterations=80
        )
        feasible = batch.converged
        q = np.full(theta.shape, np.nan)
        q[feasible] = _log_hmm_ratio(batch.stiffness[feasible], theta[feasible])
        arrays[f"q_{criterion.value}"] = q
        arrays[f"feasible_{criterion.value}"] = feasible
        arrays[f"trusted_{criterion.value}"] = _smooth_nodes(q)
    meta = {
        "version": TABLE_FORMAT_VERSION,
        "theta_range_rad": list(grid.theta_range),
        "log_s_range": list(grid.log_s_range),
        "log_c_range": list(grid.log_c_range),
        "shape": list(grid.shape),
        "rtol": rtol,
        "groups": "theta0 (rad), s = sqrt(g L0)/u, c = -vy0/sqrt(g L0); q = log(K / K_HMM)",
    }
    arrays["meta"] = np.array(json.dumps(meta, sort_keys=True))
    arrays["content_hash"] = np.array(_content_hash(arrays))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as handle:
        np.savez_compressed(handle, **arrays)
    load_table.cache_clear()
    return path


def _smooth_nodes(q: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Feasible nodes whose second differences along every axis stay within SMOOTHNESS_TOLERANCE.

    A large second difference condemns its centre node: an off-branch node or a jump between two nodes
    makes the centred differences at both of them large.
    """
    trusted = np.isfinite(q)
    for axis in range(q.ndim):
        with np.errstate(invalid="ignore"):
            rough = np.abs(np.diff(q, 2, axis=axis)) > SMOOTHNESS_TOLERANCE  # NaN compares False
        index = [slice(None)] * q.ndim
        index[axis] = slice(1, q.shape[axis] - 1)
        trusted[tuple(index)] &= ~rough
    return trusted


class StiffnessTable(NamedTuple):
    """A loaded table: its grid and, per criterion, ``q = log(K/K_HMM)``, the feasibility mask (the solver
    found a stance solution at the node) and the trusted mask (feasible and smooth: used to interpolate).

    Attributes:
        grid: the nodes.
        q: per criterion, ``log(K/K_HMM)`` at each node.
        feasible: per criterion, whether the solver found a stance solution at the node.
        trusted: per criterion, feasible and smooth: the nodes used to interpolate.
        codes: per criterion, each cell's interpolation (tricubic, trilinear) or reason code (:func:`cell_codes`).
        content_hash: the hash of the table's content, checked on load.
    """

    grid: Grid
    q: dict[str, NDArray[np.float64]]
    feasible: dict[str, NDArray[np.bool_]]
    trusted: dict[str, NDArray[np.bool_]]
    codes: dict[str, NDArray[np.int8]]
    content_hash: str


@functools.lru_cache(maxsize=4)
def load_table(path: str | Path = DEFAULT_TABLE_PATH) -> StiffnessTable:
    """Load a table and check its content hash.

    Raises:
        ValueError: the file's content does not match its stored hash, or its format is unknown.
    """
    with np.load(Path(path), allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    stored = str(arrays.pop("content_hash"))
    if _content_hash(arrays) != stored:
        raise ValueError(f"stiffness table {path} is corrupt: its content hash does not match (rebuild it)")
    meta = json.loads(str(arrays["meta"]))
    if meta.get("version") != TABLE_FORMAT_VERSION:
        raise ValueError(f"stiffness table {path} has format version {meta.get('version')!r}, "
                         f"expected {TABLE_FORMAT_VERSION}")
    grid = Grid(tuple(meta["theta_range_rad"]), tuple(meta["log_s_range"]), tuple(meta["log_c_range"]),
                tuple(meta["shape"]))
    names = [c.value for c in StiffnessCriterion]
    q = {n: np.ascontiguousarray(arrays[f"q_{n}"]) for n in names}
    feasible = {n: np.ascontiguousarray(arrays[f"feasible_{n}"]) for n in names}
    trusted = {n: np.ascontiguousarray(arrays[f"trusted_{n}"]) for n in names}
    codes = {n: cell_codes(feasible[n], trusted[n]) for n in names}
    return StiffnessTable(grid, q, feasible, trusted, codes, stored)


@numba.njit(cache=True, inline="always")
def _cubic_weights(t):
    # 4-point Lagrange weights at nodes -1, 0, 1, 2 for 0 <= t <= 1 (exact for cubics).
    return (
        -t * (t - 1.0) * (t - 2.0) / 6.0,
        (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
        -(t + 1.0) * t * (t - 2.0) / 2.0,
        (t + 1.0) * t * (t - 1.0) / 6.0,
    )


@numba.njit(cache=True, inline="always")
def _locate_axis(value, low, high, n):
    # Cell index i (0..n-2), fraction t in [0, 1], and the stencil start (i-1 clamped to stay inside).
    position = (value - low) / (high - low) * (n - 1)
    i = min(max(int(math.floor(position)), 0), n - 2)
    t = position - i
    start = min(max(i - 1, 0), n - 4)
    return i, t, start


#: Per-cell interpolation codes (see :func:`cell_codes`).
_CUBIC, _LINEAR = 10, 11


def cell_codes(feasible: NDArray[np.bool_], trusted: NDArray[np.bool_]) -> NDArray[np.int8]:
    """Per cell (shape ``n - 1`` per axis): tricubic, trilinear, or a reason code (NO_SOLUTION, UNRESOLVED).

    Tricubic where the whole 4x4x4 stencil is trusted, trilinear where only the 8 corners are; why
    precomputed: the lookup then reads one byte per element instead of 72 mask entries.
    """
    n0, n1, n2 = feasible.shape
    corners_feasible = np.ones((n0 - 1, n1 - 1, n2 - 1), dtype=bool)
    corners_trusted = np.ones_like(corners_feasible)
    for di in range(2):
        for dj in range(2):
            for dk in range(2):
                corners_feasible &= feasible[di:n0 - 1 + di, dj:n1 - 1 + dj, dk:n2 - 1 + dk]
                corners_trusted &= trusted[di:n0 - 1 + di, dj:n1 - 1 + dj, dk:n2 - 1 + dk]
    stencil = np.ones_like(corners_feasible)
    starts = [np.clip(np.arange(n - 1) - 1, 0, n - 4) for n in (n0, n1, n2)]
    for di in range(4):
        for dj in range(4):
            for dk in range(4):
                stencil &= trusted[np.ix_(starts[0] + di, starts[1] + dj, starts[2] + dk)]
    codes = np.where(stencil & corners_trusted, _CUBIC, _LINEAR).astype(np.int8)
    codes[~corners_trusted] = UNRESOLVED
    codes[~corners_feasible] = NO_SOLUTION
    return codes


def _interpolate_elements(m, L0, theta, u, vy0, g, q, codes, ranges, out, reason):
    # Stiffness in N/m per element: the groups, the cell lookup and K_HMM exp(q), fused in one pass.
    n0, n1, n2 = q.shape
    for e in numba.prange(theta.shape[0]):
        root = math.sqrt(g[e] * L0[e])
        a = theta[e]
        b = math.log(root / u[e])
        c = math.log(-vy0[e] / root) if vy0[e] < 0.0 else -math.inf
        if not (ranges[0] <= a <= ranges[1] and ranges[2] <= b <= ranges[3] and ranges[4] <= c <= ranges[5]):
            out[e] = math.nan
            reason[e] = OUTSIDE_TABLE
            continue
        i, ti, si = _locate_axis(a, ranges[0], ranges[1], n0)
        j, tj, sj = _locate_axis(b, ranges[2], ranges[3], n1)
        k, tk, sk = _locate_axis(c, ranges[4], ranges[5], n2)
        code = codes[i, j, k]
        if code < _CUBIC:
            out[e] = math.nan
            reason[e] = code
            continue
        total = 0.0
        if code == _CUBIC:
            # The stencil may be shifted at the table's edges: weights at the shifted offsets.
            wi = _cubic_weights(ti + (i - si) - 1.0)
            wj = _cubic_weights(tj + (j - sj) - 1.0)
            wk = _cubic_weights(tk + (k - sk) - 1.0)
            for di in range(4):
                for dj in range(4):
                    row = q[si + di, sj + dj]
                    partial = wk[0] * row[sk] + wk[1] * row[sk + 1] + wk[2] * row[sk + 2] + wk[3] * row[sk + 3]
                    total += wi[di] * wj[dj] * partial
        else:
            for di in range(2):
                wa = ti if di == 1 else 1.0 - ti
                for dj in range(2):
                    wb = tj if dj == 1 else 1.0 - tj
                    row = q[i + di, j + dj]
                    total += wa * wb * ((1.0 - tk) * row[k] + tk * row[k + 1])
        out[e] = hmm_kernel(m[e], L0[e], a, u[e], vy0[e], g[e])[1] * math.exp(total)
        reason[e] = OK


_interpolate_parallel = numba.njit(cache=True, parallel=True)(_interpolate_elements)
# Small inputs skip the thread pool: waking it costs more than interpolating a few elements.
_interpolate_serial = numba.njit(cache=True)(_interpolate_elements)
#: Below this many elements the lookup runs on one thread.
_PARALLEL_THRESHOLD = 4096


def table_stiffness(
    mass: ArrayLike,
    leg_length: ArrayLike,
    touchdown_angle: ArrayLike,
    forward_speed: ArrayLike,
    vertical_speed: ArrayLike,
    *,
    gravity: ArrayLike = 9.81,
    criterion: str = "time",
    return_reason: bool = False,
    table_path: str | Path | None = None,
):
    """The exact stiffness ``K_time`` or ``K_sym`` (N/m) interpolated from the precomputed table.

    Within 1 % of :func:`slip_model.stance.numerical_stiffness` over the declared domain (see the module
    docstring) at a fraction of a microsecond per element; why: a controller or a sweep can then use the
    exact reference instead of a closed form.

    Args:
        mass: point mass m in kg (this and the next five broadcast together).
        leg_length: rest length L0 in m.
        touchdown_angle: theta0 in rad.
        forward_speed: u in m/s.
        vertical_speed: vy0 in m/s, <= 0.
        gravity: m/s^2, > 0.
        criterion: ``"time"`` or ``"symmetric"``.
        return_reason: also return why each element is NaN: ``"ok"``, ``"no_solution"`` (the table
            marks no stance solution there: the mass cannot vault, or no k meets the criterion) or
            ``"outside_table"`` (the dimensionless groups lie outside the table's grid) or ``"unresolved"``
            (a solution exists at the cell's nodes but jumps between branches there: interpolation would
            not be within 1 %).
        table_path: a table file other than the shipped one.

    Returns:
        Stiffness in N/m (float for scalar input, ndarray otherwise; NaN where there is no value), or
        ``(stiffness, reason)`` with ``reason`` a str or an array of str when ``return_reason``.

    Raises:
        ValueError: naming a bad argument; or the table file fails its content-hash check.
    """
    criterion = stiffness_criterion(criterion)
    if not isinstance(return_reason, bool):
        raise ValueError(f"return_reason must be a bool, got {return_reason!r}")
    fast = fast_scalar_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if fast is not None:
        # Plain scalars: skip numpy's validation and broadcasting (tens of microseconds on one element).
        td = tuple(np.array(v) for v in fast)
    else:
        td = validate_touchdown(mass, leg_length, touchdown_angle, forward_speed, vertical_speed, gravity)
    if np.any(td[5] <= 0):
        raise ValueError(f"gravity must be > 0 m/s^2 for the table (its groups divide by sqrt(g L0)), "
                         f"got {td[5].tolist()!r}")
    table = load_table(DEFAULT_TABLE_PATH if table_path is None else table_path)
    shape = td[0].shape
    flat = [np.ravel(a) for a in td]
    grid = table.grid
    ranges = np.array([*grid.theta_range, *grid.log_s_range, *grid.log_c_range])
    out = np.empty(flat[0].shape[0])
    reason = np.empty(flat[0].shape[0], dtype=np.int8)
    name = criterion.value
    interpolate = _interpolate_parallel if out.shape[0] >= _PARALLEL_THRESHOLD else _interpolate_serial
    interpolate(*flat, table.q[name], table.codes[name], ranges, out, reason)
    stiffness = out.reshape(shape)
    if stiffness.ndim == 0:
        value = float(stiffness)
        return (value, REASONS[int(reason[0])]) if return_reason else value
    if return_reason:
        return stiffness, np.array(REASONS)[reason].reshape(shape)
    return stiffness


# Its kernels call closed_form_kernels': their cache must follow that file too (slip_model.numba_cache).
drop_stale_cache(globals(), depends_on=[closed_form_kernels.__file__])
