"""MuJoCo's C API as numba sees it: the few engine functions the compiled hop loop calls, and the
numpy views of one model and data that it reads and writes.

The functions are looked up by name in the ``libmujoco`` that ships inside the ``mujoco`` wheel (the
library its Python bindings run on, so both act on the same structs), loaded once into LLVM's symbol
table: compiled code that calls them can then be cached on disk, since it refers to them by name,
not by an address that changes from process to process. Struct pointers are ``MjModel._address`` /
``MjData._address`` of the live objects (an unpickled env has new ones): :func:`views_of` reads them
afresh.

At import the library is chosen deterministically (:func:`library_path`) and its ``mj_versionString()``
must equal ``mujoco.__version__`` (ImportError naming both otherwise). What compiled code takes from
MuJoCo beyond the function names reaches it at run time (the warning indices, in :class:`MujocoViews`)
or through the cache stamp (:data:`CACHE_KEY`): a kernel cached under one MuJoCo version is never run
under another.
"""

from __future__ import annotations

import ctypes
import re
import warnings
from pathlib import Path
from typing import NamedTuple

import llvmlite.binding
import mujoco
import numpy as np
from numba import types


def _version_key(path: Path) -> tuple[int, ...]:
    """The version numbers in a library's file name (``libmujoco.so.3.2.1`` -> ``(3, 2, 1)``)."""
    return tuple(int(part) for part in re.findall(r"\d+", path.name.split("mujoco", 1)[1]))


def library_path(package: Path, bindings_version: str) -> Path:
    """The ``libmujoco`` of the bindings in ``package`` (the wheel's folder), chosen deterministically.

    One candidate is that one; of several, the one whose file name carries ``bindings_version`` exactly.
    Raises ImportError naming the folder and the candidates when there is none, or several and none of
    that version: a guess would load a library the bindings do not run on.
    """
    found = sorted({*package.glob("libmujoco.so*"), *package.glob("libmujoco*.dylib"), *package.glob("mujoco.dll")})
    if not found:
        raise ImportError(f"no libmujoco shared library in {package}: the compiled hop loop needs the mujoco wheel's")
    if len(found) == 1:
        return found[0]
    wanted = tuple(int(part) for part in re.findall(r"\d+", bindings_version))
    matching = [path for path in found if _version_key(path) == wanted]
    if len(matching) != 1:
        names = ", ".join(path.name for path in found)
        raise ImportError(f"{len(found)} MuJoCo libraries in {package} ({names}) and not exactly one of the "
                          f"bindings' version {bindings_version}: cannot tell which one the bindings run on")
    return matching[0]


def native_version(path: Path) -> str:
    """``mj_versionString()`` of the shared library at ``path`` (e.g. ``"3.2.1"``)."""
    function = ctypes.CDLL(str(path)).mj_versionString
    function.restype = ctypes.c_char_p
    function.argtypes = []
    return function().decode()


def check_versions(native: str, bindings: str, path: Path) -> None:
    """Raise ImportError (one line, both named) unless the library's version is the bindings' version.

    The compiled loop writes MuJoCo's structs through the bindings' objects and steps them with the
    library's functions: another library's struct layout would be read and written in silence.
    """
    if native != bindings:
        raise ImportError(f"MuJoCo library {path} is version {native} but the Python bindings (mujoco.__version__) "
                          f"are {bindings}: reinstall mujoco so that both are one version")


#: The MuJoCo build the golden hops (``tests/data/golden_hops*.json``), the shipped models and every published
#: figure were recorded with (``constraints-cpu.txt`` pins it); another build moves hops in the last bits.
REFERENCE_MUJOCO_VERSION = "4.0.1"


def reference_build_warning(version: str) -> str | None:
    """The one-line warning for a MuJoCo ``version`` other than :data:`REFERENCE_MUJOCO_VERSION` (None for it)."""
    if version == REFERENCE_MUJOCO_VERSION:
        return None
    return (f"MuJoCo {version} is not {REFERENCE_MUJOCO_VERSION}, the build the golden hops and the published "
            f"figures were recorded with: hops may differ from them in the last bits (pip install -c "
            f"constraints-cpu.txt pins {REFERENCE_MUJOCO_VERSION})")


def warn_if_not_reference_build() -> None:
    """Warn (a ``UserWarning``, once per call site) when the installed MuJoCo is not the reference build."""
    message = reference_build_warning(mujoco.__version__)
    if message is not None:
        warnings.warn(message, UserWarning, stacklevel=3)


#: The shared library the compiled code calls: the wheel's own, of the bindings' version.
LIBRARY_PATH = library_path(Path(mujoco.__file__).resolve().parent, mujoco.__version__)
#: Its ``mj_versionString()``, checked against ``mujoco.__version__`` at import.
NATIVE_VERSION = native_version(LIBRARY_PATH)
check_versions(NATIVE_VERSION, mujoco.__version__, LIBRARY_PATH)
llvmlite.binding.load_library_permanently(str(LIBRARY_PATH))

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
#: Their indices in ``d.warning`` of this MuJoCo version, handed to compiled code at run time (in
#: :class:`MujocoViews`), never frozen into it: MuJoCo renumbers its warnings between versions.
UNSTABLE_WARNING_INDICES = np.array([int(w) for w in UNSTABLE_WARNINGS], dtype=np.int64)
UNSTABLE_WARNING_INDICES.flags.writeable = False

#: What compiled code of this MuJoCo binding depends on beyond its sources: the library's version
#: (its functions' behaviour and struct layout). :func:`slip_model.numba_cache.drop_stale_cache` puts it
#: in the cache's stamp, so a cache written under another version is deleted, not run.
CACHE_KEY = f"mujoco {NATIVE_VERSION}"


class MujocoViews(NamedTuple):
    """One model and data as the compiled code takes them: the struct addresses and numpy views
    of the arrays it reads or writes (views of MuJoCo's own memory, so a write is MuJoCo's)."""

    model_address: int
    data_address: int
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray
    actuator_force: np.ndarray
    actuator_velocity: np.ndarray
    qfrc_spring: np.ndarray
    dof_damping: np.ndarray
    geom_xpos: np.ndarray
    sensordata: np.ndarray
    energy: np.ndarray
    subtree_angmom: np.ndarray
    #: ``d->subtree_linvel``: row 0 (the world's subtree) is the whole hopper's centre-of-mass velocity.
    subtree_linvel: np.ndarray
    #: ``d->subtree_com``: row 0 is the whole hopper's centre of mass.
    subtree_com: np.ndarray
    warning_counts: np.ndarray
    actuator_gainprm: np.ndarray
    actuator_biasprm: np.ndarray
    jnt_stiffness: np.ndarray
    qpos_spring: np.ndarray
    xfrc_applied: np.ndarray
    #: :data:`UNSTABLE_WARNING_INDICES` (indices into ``warning_counts``).
    unstable_warning_indices: np.ndarray


#: The :class:`MujocoViews` that are ``mjModel`` arrays of the same name; the other arrays are ``mjData``'s,
#: but for ``warning_counts`` (``d.warning.number``).
MODEL_VIEWS = ("dof_damping", "actuator_gainprm", "actuator_biasprm", "jnt_stiffness", "qpos_spring")


def views_of(model: mujoco.MjModel, data: mujoco.MjData) -> MujocoViews:
    """The :class:`MujocoViews` of ``model`` and ``data`` as they are in memory now."""
    special = {
        "model_address": int(model._address),
        "data_address": int(data._address),
        "warning_counts": data.warning.number,
        "unstable_warning_indices": UNSTABLE_WARNING_INDICES,
    }
    return MujocoViews(
        **special,
        **{name: getattr(model if name in MODEL_VIEWS else data, name)
           for name in MujocoViews._fields if name not in special},
    )
