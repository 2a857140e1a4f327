"""The MuJoCo binding of the compiled hop loop is version-aware (slip_env.mujoco_native).

The library is chosen deterministically and must be the bindings' version (a one-line ImportError
naming both otherwise); the warning indices reach compiled code at run time; and a kernel cached under
one MuJoCo version is recompiled, not run, under another (the cache stamp holds the version).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from slip_env import hop_kernel, mujoco_native
from slip_env.hopper import SlipHopperEnv
from slip_env.mujoco_native import check_versions, library_path, native_version

ROOT = Path(__file__).resolve().parent.parent


def _python(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    """``code`` in a fresh interpreter on this checkout."""
    full_env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl", **env}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full_env, cwd=ROOT,
                          timeout=600)


def test_the_loaded_library_reports_the_bindings_version() -> None:
    # The bindings' own mj_versionString() is the library they were linked with: an independent reading.
    assert native_version(mujoco_native.LIBRARY_PATH) == mujoco.mj_versionString() == mujoco.__version__
    assert mujoco_native.LIBRARY_PATH.parent == Path(mujoco.__file__).resolve().parent
    assert mujoco_native.CACHE_KEY.split() == ["mujoco", mujoco.__version__]


def test_the_library_is_chosen_by_the_bindings_version_never_by_name_order(tmp_path: Path) -> None:
    (tmp_path / "libmujoco.so.3.1.0").touch()
    assert library_path(tmp_path, "3.2.1") == tmp_path / "libmujoco.so.3.1.0"  # the only one: the wheel's
    (tmp_path / "libmujoco.so.3.10.0").touch()
    (tmp_path / "libmujoco.so.3.2.1").touch()
    # sorted() would put 3.1.0 first, then 3.10.0: the bindings' version is neither.
    assert library_path(tmp_path, "3.2.1") == tmp_path / "libmujoco.so.3.2.1"
    assert library_path(tmp_path, "3.10.0") == tmp_path / "libmujoco.so.3.10.0"
    with pytest.raises(ImportError, match=r"3 MuJoCo libraries .*libmujoco\.so\.3\.1\.0.* version 3\.3\.0"):
        library_path(tmp_path, "3.3.0")
    with pytest.raises(ImportError, match="no libmujoco shared library in"):
        library_path(tmp_path / "nothing", "3.2.1")


def test_a_version_mismatch_is_one_line_naming_both() -> None:
    check_versions("3.2.1", "3.2.1", Path("libmujoco.so.3.2.1"))
    with pytest.raises(ImportError) as raised:
        check_versions("3.6.0", "3.2.1", Path("libmujoco.so.3.6.0"))
    message = str(raised.value)
    assert "\n" not in message and "version 3.6.0" in message and "are 3.2.1" in message


def test_bindings_of_another_version_fail_the_import_by_name() -> None:
    # The bindings claim another version than the library in their wheel reports.
    result = _python("import mujoco\nmujoco.__version__ = '3.5.0'\nimport slip_env.mujoco_native")
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: MuJoCo library ")
    assert f"is version {mujoco.__version__}" in last and "(mujoco.__version__) are 3.5.0" in last


def test_the_warning_indices_reach_the_kernel_at_run_time() -> None:
    env = SlipHopperEnv()
    env.reset(seed=0, options={"target_speed": 2.0})
    views = env.sim._views
    names = ("mjWARN_BADQACC", "mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL")
    expected = sorted(int(getattr(mujoco.mjtWarning, name)) for name in names)
    assert sorted(views.unstable_warning_indices.tolist()) == expected
    assert not hop_kernel.has_unstable_warning(views)
    env.data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number = 1
    assert hop_kernel.has_unstable_warning(views)
    # Another numbering (as another MuJoCo version has) is what the same compiled code then checks.
    other = np.array([int(mujoco.mjtWarning.mjWARN_INERTIA)], dtype=np.int64)
    assert not hop_kernel.has_unstable_warning(views._replace(unstable_warning_indices=other))
    env.data.warning[int(mujoco.mjtWarning.mjWARN_INERTIA)].number = 1
    assert hop_kernel.has_unstable_warning(views._replace(unstable_warning_indices=other))
    env.close()


#: A short episode under the subprocess's numba settings: its rewards and observations, as JSON; then a bad
#: index handed to the compiled loop (what bounds checking must turn into an IndexError).
BOUNDS_CHECKED_EPISODE = """
import json
import slip_env.mujoco_native as native
{fake}
import numba
import numpy as np
from baselines.registry import make_policy
from slip_env import hop_kernel
from slip_env.hopper import SlipHopperEnv
env = SlipHopperEnv()
policy = make_policy("tmm", env)
obs, _ = env.reset(seed=1, options={"target_speed": 3.0})
rows = []
for _ in range(4):
    obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
    rows.append([float(reward), *map(float, obs)])
    assert not terminated, info["termination"]
bad = env.sim._views._replace(unstable_warning_indices=np.array([10**6], dtype=np.int64))
try:
    hop_kernel.has_unstable_warning(bad)
    caught = None
except IndexError as error:
    caught = str(error)
stats = hop_kernel.hop_kernel.stats
print(json.dumps({"boundscheck": numba.config.BOUNDSCHECK, "rows": rows, "caught": caught,
                  "cache": [sum(stats.cache_hits.values()), sum(stats.cache_misses.values())]}))
"""


def _bounds_checked_episode(cache_dir: Path, fake: str = "") -> dict:
    result = _python(BOUNDS_CHECKED_EPISODE.replace("{fake}", fake), NUMBA_BOUNDSCHECK="1",
                     NUMBA_CACHE_DIR=str(cache_dir))
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def checked_cache(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """A fresh numba cache and the bounds-checked episode that compiled the hop loop into it."""
    cache = tmp_path_factory.mktemp("numba-cache")
    return cache, _bounds_checked_episode(cache)


@pytest.mark.slow  # a cold compile of the hop loop with bounds checks, in a fresh interpreter
def test_a_short_episode_runs_with_numba_bounds_checks_and_a_fresh_cache(checked_cache: tuple[Path, dict]) -> None:
    from baselines.registry import make_policy

    cache, checked = checked_cache
    assert checked["boundscheck"] == 1 and checked["cache"] == [0, 1]  # compiled here, into the fresh cache
    assert checked["caught"] is not None and "out of bounds" in checked["caught"]  # the checks are compiled in
    assert any(cache.rglob("hop_kernel.*.nbi"))
    # Bounds checks change nothing: the same episode in this process (its own cache, no checks).
    env = SlipHopperEnv()
    policy = make_policy("tmm", env)
    obs, _ = env.reset(seed=1, options={"target_speed": 3.0})
    rows = []
    for _ in range(4):
        obs, reward, *_ = env.step(policy.predict(obs)[0])
        rows.append([float(reward), *map(float, obs)])
    assert checked["rows"] == rows
    env.close()


@pytest.mark.slow  # a warm run and a cold compile of the hop loop in fresh interpreters
def test_a_kernel_cached_under_another_mujoco_version_is_recompiled(checked_cache: tuple[Path, dict]) -> None:
    cache, first = checked_cache
    assert first["cache"] == [0, 1]  # compiled and written under this MuJoCo version
    assert _bounds_checked_episode(cache)["cache"] == [1, 0]  # the same version: read back (the control)
    # The same sources under another MuJoCo version: the cache is dropped and the loop compiled anew.
    again = _bounds_checked_episode(cache, fake="native.CACHE_KEY = 'mujoco 3.5.0'")
    assert again["cache"] == [0, 1] and again["rows"] == first["rows"]
    stamps = {p.name for p in cache.rglob("*.sources-sha256")}
    laws = {f"{name}.sources-sha256" for name in ("numerics", "kinematics", "flight", "stance", "events", "period")}
    assert {"hop_kernel.sources-sha256", "liftoff.sources-sha256", *laws} <= stamps


def test_another_mujoco_build_is_named_when_the_env_is_built(monkeypatch: pytest.MonkeyPatch) -> None:
    import warnings

    import gymnasium as gym

    from slip_env import mujoco_native

    assert mujoco_native.reference_build_warning(mujoco_native.REFERENCE_MUJOCO_VERSION) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the reference build (constraints-cpu.txt) builds without a warning
        gym.make("SlipHopper-v0").close()
    monkeypatch.setattr(mujoco_native, "REFERENCE_MUJOCO_VERSION", "3.9.9")
    with pytest.warns(UserWarning, match=r"MuJoCo 4\.0\.1 is not 3\.9\.9"):
        gym.make("SlipHopper-v0").close()
