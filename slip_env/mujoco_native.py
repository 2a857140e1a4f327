"""MuJoCo's C API as numba sees it: the few engine functions the compiled hop loop calls, and the
numpy views of one model and data that it reads and writes.

The functions are looked up by name in the ``libmujoco`` that ships inside the ``mujoco`` wheel (the
library its Python bindings run on, so both act on the same structs), loaded once into LLVM's symbol
table: compiled code that calls them can then be cached on disk, since it refers to them by name,
not by an address that changes from process to process. Struct pointers are ``MjModel._address`` /
``MjData._address`` of the live objects (an unpickled env has new ones): :func:`views_of` reads them
afresh.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import llvmlite.binding
import mujoco
import numpy as np
from numba import types


def _library_path() -> Path:
    """The ``libmujoco`` beside the bindings' extension modules (one per wheel)."""
    package = Path(mujoco.__file__).resolve().parent
    found = sorted(package.glob("libmujoco.so*")) + sorted(package.glob("libmujoco*.dylib"))
    found += sorted(package.glob("mujoco.dll"))
    if not found:
        raise ImportError(f"no libmujoco shared library in {package}: the compiled hop loop needs the mujoco wheel's")
    return found[0]


llvmlite.binding.load_library_permanently(str(_library_path()))

# Pointers pass as machine-size integers (the C ABI passes both in the same registers).
_MODEL_DATA = types.void(types.intp, types.intp)
#: ``mj_step(const mjModel*, mjData*)``: one physics step at ``m->opt.timestep``.
mj_step = types.ExternalFunction("mj_step", _MODEL_DATA)
#: ``mj_energyPos``: potential energy (gravity + springs) into ``d->energy[0]``.
mj_energy_pos = types.ExternalFunction("mj_energyPos", _MODEL_DATA)
#: ``mj_energyVel``: kinetic energy into ``d->energy[1]``.
mj_energy_vel = types.ExternalFunction("mj_energyVel", _MODEL_DATA)
#: ``mj_subtreeVel``: ``d->subtree_linvel`` and ``d->subtree_angmom``.
mj_subtree_vel = types.ExternalFunction("mj_subtreeVel", _MODEL_DATA)

#: MuJoCo warnings that mean the simulation went unstable or overflowed.
UNSTABLE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_CONTACTFULL,
    mujoco.mjtWarning.mjWARN_CNSTRFULL,
)
#: Their indices in ``d.warning`` (a tuple: a compile-time constant for numba).
UNSTABLE_WARNING_INDICES = tuple(int(w) for w in UNSTABLE_WARNINGS)


class MujocoViews(NamedTuple):
    """One model and data as the compiled code takes them: the struct addresses and numpy views
    of the arrays it reads or writes (views of MuJoCo's own memory, so a write is MuJoCo's)."""

    model_address: int
    data_address: int
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    geom_xpos: np.ndarray
    sensordata: np.ndarray
    energy: np.ndarray
    subtree_angmom: np.ndarray
    warning_counts: np.ndarray
    actuator_gainprm: np.ndarray
    actuator_biasprm: np.ndarray
    jnt_stiffness: np.ndarray
    qpos_spring: np.ndarray
    xfrc_applied: np.ndarray


def views_of(model: mujoco.MjModel, data: mujoco.MjData) -> MujocoViews:
    """The :class:`MujocoViews` of ``model`` and ``data`` as they are in memory now."""
    return MujocoViews(
        model_address=int(model._address),
        data_address=int(data._address),
        qpos=data.qpos,
        qvel=data.qvel,
        ctrl=data.ctrl,
        geom_xpos=data.geom_xpos,
        sensordata=data.sensordata,
        energy=data.energy,
        subtree_angmom=data.subtree_angmom,
        warning_counts=data.warning.number,
        actuator_gainprm=model.actuator_gainprm,
        actuator_biasprm=model.actuator_biasprm,
        jnt_stiffness=model.jnt_stiffness,
        qpos_spring=model.qpos_spring,
        xfrc_applied=data.xfrc_applied,
    )
