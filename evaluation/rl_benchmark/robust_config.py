"""``configs/rl_benchmark_robust.yaml``: the robust track of ``slip-bench rl-benchmark``, strictly validated.

Two sections of the same keys: ``robust_track`` (:class:`RobustTrackConfig`, the full run) and ``quick``
(``--quick``: the same code path at tiny budgets; omitted keys take the ``robust_track`` values). A learner
row ``NAME: FILE`` is trained with the training config ``FILE`` beside the benchmark config (``seeds`` seeds
from its ``ppo.seed``, ``total_timesteps`` hops each, ``eval_every_steps`` between validations) and tested
under its registry policy (its ``learner`` section: ``ppo-residual`` or ``ppo-scratch``).

The held-out split is checked when the file is loaded, against every learner's ``randomization`` section:
the test seeds (from ``first_test_seed``) are disjoint from every seed training used (``ppo.seed`` ..
``ppo.seed + seeds - 1``, the vectorised envs' ``ppo.seed + rank`` and ``training.eval_seed``); the top
magnitude of each tested family is at or above the top of the training range it corresponds to; and the
``held_out_family`` (curbs or stairs) is not trained on at all.
"""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path
from typing import Any

from agents.config import ResidualTrainingConfig, load_training_config
from evaluation.rl_benchmark.benchmark_config import BACKENDS, TEST_PROFILES
from evaluation.shared.disturbance_families import (
    CURB_DOWN,
    CURB_UP,
    DISTURBANCES,
    MAGNITUDE_HIGH,
    RANDOM_WALK,
    STAIRS,
)
from slip_common.config import ConfigError, check_sections, from_mapping, load_yaml, require
from slip_env.disturbances import FIELD_PRESETS
from slip_env.validation import MAX_SPEED_M_PER_S
from slip_model.params import Integer, Real, Text, parameters

SECTIONS = ("robust_track", "quick")
#: The families that may be held out of training (the scripted grounds the training draws as a family).
HOLDABLE_FAMILIES = ("curb", "stairs")
#: Which training range key a test family's top magnitude must reach (None: the mixes, which are named).
TRAINING_KEY: dict[str, str] = {
    "terrain_step_std_m": "terrain_step_std_m",
    "push_impulse_n_s": "push_impulse_n_s",
    "observation_noise_std": "observation_noise_std",
    "stiffness_error_std": "stiffness_error_std",
    "touchdown_angle_error_std_deg": "touchdown_angle_error_std_deg",
    RANDOM_WALK: "random_walk_std_m",
    CURB_DOWN: "curb_m",
    CURB_UP: "curb_m",
    STAIRS: "stairs_m",
}
#: The training range key of each holdable family.
HELD_OUT_KEY = {"curb": "curb_m", "stairs": "stairs_m"}
#: The test families of each holdable family.
HELD_OUT_TEST_FAMILIES = {"curb": (CURB_DOWN, CURB_UP), "stairs": (STAIRS,)}


@parameters
class RobustTrackConfig:
    """The robust track: its learners and their training budget, the rows beside them, the test conditions.

    * ``learners``: row name -> training config file (beside this file); ``seeds`` runs of each,
      ``total_timesteps`` hops each (one env step is one hop), validated every ``eval_every_steps`` hops (the
      learning curves' points); ``max_wall_time_s`` a safety net only. ``training_overrides``: ``section.key``
      values laid over every learner's config (the quick path's small rollouts).
    * ``policies``: the rows beside the learners, registry names (the analytic policies, the shipped
      flat-trained ``ppo-residual``), each run on every test episode.
    * Flat profiles: ``profiles`` x ``profile_seeds`` (every learner run on each: the speed-RMSE ratio to TMM).
    * Mixes (``mixes``, the env's field presets): ``mix_seeds`` seeds at each speed of each band of
      ``mix_speed_bands`` (a band pools its speeds), ``mix_hops`` hops at a constant target.
    * Families (``families``: the robustness job's disturbances, each a magnitude sweep whose last value is
      its top): ``family_seeds`` seeds at the top magnitude and ``sweep_seeds`` at the others, at every speed of
      ``family_speeds``, ``family_hops`` hops; pushes with ``push_probability`` per hop; curbs and stairs
      from landing ``scripted_step_hop + 1``.
    * Test seeds count from ``first_test_seed``. A learner's runs of a condition are split over its seeds
      (test seed index ``i`` runs on seed model ``i mod seeds``), so that its pooled row holds as many runs as
      TMM's, each paired with TMM's run of the same seed and speed (the same seeded disturbances).
    * ``held_out_family``: ``curb`` or ``stairs``, the family no learner may train on (checked).
    * Statistics: ``bootstrap_samples`` rliable samples seeded by ``bootstrap_seed``; ``settle_hops`` hops
      left out of the settled speed RMSE. Where: ``backend`` (``local`` or ``ray``), ``ray_address``,
      ``workers`` (training runs at a time; the evaluation uses ``workers x ppo.n_envs`` processes).
    """

    learners: dict[Text, Text] = dataclasses.field(
        default_factory=lambda: {"ppo-residual-robust": "ppo_robust.yaml",
                                 "ppo-scratch-robust": "ppo_scratch_robust.yaml"})
    seeds: Integer = 5
    total_timesteps: Integer = 46080
    eval_every_steps: Integer = 4608
    max_wall_time_s: Real = 72000.0
    training_overrides: dict[Text, Any] = dataclasses.field(default_factory=dict)
    policies: tuple[Text, ...] = ("tmm", "hmm", "numerical", "table", "ppo-residual")
    profiles: tuple[Text, ...] = TEST_PROFILES
    profile_seeds: Integer = 3
    mixes: tuple[Text, ...] = tuple(FIELD_PRESETS)
    mix_speed_bands: dict[Text, tuple[Real, ...]] = dataclasses.field(
        default_factory=lambda: {"3-9": (3.0, 5.0, 7.0, 9.0), "10-15": (10.0, 12.0, 13.0, 15.0)})
    mix_seeds: Integer = 50
    mix_hops: Integer = 30
    families: dict[Text, tuple[Real, ...]] = dataclasses.field(default_factory=lambda: {
        "terrain_step_std_m": (0.02, 0.04, 0.08), "push_impulse_n_s": (15.0, 30.0, 60.0),
        "observation_noise_std": (0.02, 0.05, 0.1), "stiffness_error_std": (0.1, 0.2, 0.3),
        RANDOM_WALK: (0.01, 0.02, 0.04), CURB_DOWN: (0.04, 0.09, 0.15), CURB_UP: (0.04, 0.09, 0.15),
        STAIRS: (0.01, 0.02, 0.03)})
    family_speeds: tuple[Real, ...] = (3.0, 6.0, 9.0, 12.0)
    family_seeds: Integer = 50
    sweep_seeds: Integer = 10
    family_hops: Integer = 20
    scripted_step_hop: Integer = 5
    push_probability: Real = 0.5
    first_test_seed: Integer = 20000
    settle_hops: Integer = 4
    held_out_family: Text = "stairs"
    bootstrap_samples: Integer = 2000
    bootstrap_seed: Integer = 0
    backend: Text = "local"
    ray_address: Text | None = None
    workers: Integer = 1

    def __post_init__(self) -> None:
        from baselines.registry import known_policies

        require(len(self.learners) >= 1, "learners must name at least one learner (row name: training config file)")
        require(all(name.strip() and file.endswith((".yaml", ".yml")) and Path(file).name == file
                    for name, file in self.learners.items()),
                "learners must map row names to training YAML file names beside this config, got "
                f"{dict(self.learners)}")
        require(self.seeds >= 2, f"seeds must be >= 2 (an interval needs more than one run), got {self.seeds}")
        require(self.total_timesteps >= 1, f"total_timesteps must be >= 1, got {self.total_timesteps}")
        require(1 <= self.eval_every_steps <= self.total_timesteps,
                f"eval_every_steps must be in [1, total_timesteps], got {self.eval_every_steps}")
        require(self.max_wall_time_s > 0, f"max_wall_time_s must be > 0, got {self.max_wall_time_s}")
        require("tmm" in self.policies, "policies must hold tmm (every paired test is against it)")
        require(len(set(self.policies)) == len(self.policies), f"policies must not repeat a name, got {self.policies}")
        unknown = [p for p in self.policies if p not in known_policies()]
        require(not unknown, f"policies: unknown name(s) {unknown}; known: {', '.join(known_policies())}")
        clash = sorted(set(self.policies) & set(self.learners))
        require(not clash, f"learners and policies share the row name(s) {clash}; rename the learner rows")
        bad_profiles = [p for p in self.profiles if p not in TEST_PROFILES]
        require(not bad_profiles, f"profiles must be among {', '.join(TEST_PROFILES)}, got {list(self.profiles)}")
        for key in ("profile_seeds", "mix_seeds", "family_seeds", "sweep_seeds"):
            require(getattr(self, key) >= 1, f"{key} must be >= 1, got {getattr(self, key)}")
        bad_mixes = [m for m in self.mixes if m not in FIELD_PRESETS]
        require(not bad_mixes, f"mixes must be among {', '.join(FIELD_PRESETS)}, got {list(self.mixes)}")
        require(bool(self.mixes) == bool(self.mix_speed_bands), "mixes and mix_speed_bands go together")
        for band, speeds in [*self.mix_speed_bands.items(), ("family_speeds", self.family_speeds)]:
            require(len(speeds) >= 1 and all(b > a for a, b in itertools.pairwise(speeds))
                    and all(0.0 <= s <= MAX_SPEED_M_PER_S for s in speeds),
                    f"{band}: speeds must be strictly increasing in [0, {MAX_SPEED_M_PER_S:g}] m/s, got {list(speeds)}")
        unknown_families = [f for f in self.families if f not in DISTURBANCES]
        require(not unknown_families,
                f"families: unknown name(s) {unknown_families}; known: {', '.join(DISTURBANCES)}")
        for family, magnitudes in self.families.items():
            require(len(magnitudes) >= 1 and all(b > a for a, b in itertools.pairwise(magnitudes))
                    and all(0.0 < m <= MAGNITUDE_HIGH[family] for m in magnitudes),
                    f"families.{family}: magnitudes must be strictly increasing in (0, {MAGNITUDE_HIGH[family]:g}], "
                    f"got {list(magnitudes)}")
        require(bool(self.families) or bool(self.mixes), "families or mixes must name a test condition")
        require(self.mix_hops >= 1 and self.family_hops >= 1, "mix_hops and family_hops must be >= 1")
        require(0 <= self.settle_hops < min(self.mix_hops, self.family_hops),
                f"settle_hops must be in [0, min(mix_hops, family_hops)), got {self.settle_hops}")
        require(0 <= self.scripted_step_hop < self.family_hops,
                f"scripted_step_hop must be in [0, family_hops), got {self.scripted_step_hop}")
        require(0.0 < self.push_probability <= 1.0, f"push_probability must be in (0, 1], got {self.push_probability}")
        require(self.first_test_seed >= 0, f"first_test_seed must be >= 0, got {self.first_test_seed}")
        require(self.held_out_family in HOLDABLE_FAMILIES,
                f"held_out_family must be one of {', '.join(HOLDABLE_FAMILIES)}, got {self.held_out_family!r}")
        require(self.bootstrap_samples >= 100, f"bootstrap_samples must be >= 100, got {self.bootstrap_samples}")
        require(self.backend in BACKENDS, f"backend must be one of {', '.join(BACKENDS)}, got {self.backend!r}")
        require(self.workers >= 1, f"workers must be >= 1, got {self.workers}")

    @property
    def test_seed_count(self) -> int:
        """How many test seeds any condition uses (the most of ``mix_seeds``, ``family_seeds``, ``sweep_seeds``,
        ``profile_seeds``)."""
        return max(self.mix_seeds, self.family_seeds, self.sweep_seeds, self.profile_seeds)

    def test_seeds(self, count: int) -> range:
        """The first ``count`` test seeds."""
        return range(self.first_test_seed, self.first_test_seed + count)


@dataclasses.dataclass(frozen=True)
class RobustTrackFile:
    """A loaded robust-track YAML: the track, the file it came from, and every learner row's training config."""

    track: RobustTrackConfig
    path: str
    learner_configs: dict[str, ResidualTrainingConfig]


def _section(data: dict[str, Any], base: RobustTrackConfig | None, path: Path, quick: bool) -> RobustTrackConfig:
    if base is None:
        return from_mapping(RobustTrackConfig, data.get("robust_track") or {}, str(path), ("robust_track",))
    if not data.get("quick"):
        raise ConfigError(f"{path}: --quick needs a quick section")
    known = {f.name for f in dataclasses.fields(base)}
    unknown = set(data["quick"]) - known
    if unknown:
        raise ConfigError(f"{path}: quick: unknown key(s) {', '.join(map(repr, sorted(unknown)))}; "
                          f"known keys: {', '.join(sorted(known))}")
    merged = {**{name: getattr(base, name) for name in known}, **data["quick"]}
    return from_mapping(RobustTrackConfig, merged, str(path), ("quick",))


def learner_training_config(track: RobustTrackConfig, path: Path, row: str) -> ResidualTrainingConfig:
    """The training config of learner row ``row``: its file beside ``path``, then ``training_overrides``, then the
    track's budget, validation points and safety-net wall time."""
    file = path.parent / track.learners[row]
    if not file.is_file():
        raise ConfigError(f"{path}: learners.{row}: its training config {file} does not exist")
    config = load_training_config(file, dict(track.training_overrides))
    every = track.eval_every_steps
    config = dataclasses.replace(
        config,
        ppo=dataclasses.replace(config.ppo, total_timesteps=track.total_timesteps),
        training=dataclasses.replace(config.training, eval_every_steps=every, checkpoint_every_steps=every,
                                     max_wall_time_s=track.max_wall_time_s),
    )
    if config.learner.name not in ("ppo-residual", "ppo-scratch", "sac-residual"):
        raise ConfigError(f"{file}: learners.{row} trains {config.learner.name!r}; the robust track tests "
                          "ppo-residual, ppo-scratch or sac-residual learners")
    return config


def check_held_out(track: RobustTrackConfig, configs: dict[str, ResidualTrainingConfig], where: str) -> None:
    """Raise ConfigError unless the test is held out of every learner's training (the module docstring's rules)."""
    first, last = track.first_test_seed, track.first_test_seed + track.test_seed_count - 1
    for row, config in configs.items():
        used = {*range(config.ppo.seed, config.ppo.seed + track.seeds + config.ppo.n_envs - 1),
                config.training.eval_seed}
        overlap = sorted(s for s in used if first <= s <= last)
        require(not overlap, f"{where}: learners.{row}: its training seeds {overlap} are test seeds "
                             f"({first}..{last}); move first_test_seed")
        randomization = config.randomization
        held = HELD_OUT_KEY[track.held_out_family]
        require(not getattr(randomization, held),
                f"{where}: learners.{row}: randomization.{held} trains on the held-out family "
                f"{track.held_out_family!r}; set it to [] or hold out another family")
        require(any(f in track.families for f in HELD_OUT_TEST_FAMILIES[track.held_out_family]),
                f"{where}: families must test the held-out family {track.held_out_family!r} "
                f"({', '.join(HELD_OUT_TEST_FAMILIES[track.held_out_family])})")
        for family, magnitudes in track.families.items():
            top = randomization.top(TRAINING_KEY[family])
            if top is None:
                continue
            require(magnitudes[-1] >= top - 1e-12,
                    f"{where}: families.{family}: its top magnitude {magnitudes[-1]:g} is below learner {row}'s "
                    f"training range top {top:g} (randomization.{TRAINING_KEY[family]}): a held-out test reaches "
                    "at least the top of training")


def load_robust_track(path: str | Path, quick: bool = False) -> RobustTrackFile:
    """Load and check a robust-track YAML (``quick``: its ``quick`` section over ``robust_track``).

    Raises ConfigError naming the file and the key: an unknown section or key, a bad value, a missing learner
    config, a test that is not held out of training.
    """
    path = Path(path)
    check_sections(path, SECTIONS)
    data: dict[str, Any] = load_yaml(path)
    if not data.get("robust_track"):
        raise ConfigError(f"{path}: a robust-track config needs a robust_track section")
    track = _section(data, None, path, False)
    if quick:
        track = _section(data, track, path, True)
    configs = {row: learner_training_config(track, path, row) for row in track.learners}
    check_held_out(track, configs, str(path))
    return RobustTrackFile(track=track, path=str(path), learner_configs=configs)


def with_track_values(config: RobustTrackFile, **values: Any) -> RobustTrackFile:
    """``config`` with command-line values for track keys (``backend``, ``workers``, ``ray_address``), checked."""
    return dataclasses.replace(config, track=dataclasses.replace(config.track, **values))
