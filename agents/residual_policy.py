"""The trained residual agent as a policy: base observation -> SlipHopper-v0 action.

:class:`ResidualPolicy` runs TMM and the PPO network side by side exactly as
:class:`agents.residual.TMMResidualWrapper` does during training, so it can be evaluated by the same
harness as the analytic policies (SB3-style ``predict`` and ``reset``).
"""

from __future__ import annotations

import hashlib
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from agents.hop_history import HopFeatures, ObservationConfig
from agents.residual import (
    ResidualConfig,
    observation_size,
    residual_observation,
    residual_to_action,
    without_retired_keys,
)
from baselines.policies import ClosedFormPolicy, PolicyConfig
from baselines.protocol import Policy, env_robot_and_strategy, require_si_actions
from slip_common.config import ConfigError, from_mapping, load_yaml
from slip_model.params import RobotConfig

PRETRAINED_DIR = Path(__file__).resolve().parent / "pretrained"


#: SHA-256 of the shipped ``ppo_residual.zip``: an SB3 zip can carry pickled code, so the one zip this
#: project loads without the user naming it is loaded only if it is the file that was committed.
SHIPPED_MODEL_SHA256 = "c886c6c7158af5f7b334ddd3d40e1093ce7a794e12d8ab6bddae1efbd5b83118"
#: The shipped generalist (``ppo_generalist.zip``, :func:`load_generalist_policy`), checked the same way.
SHIPPED_GENERALIST_SHA256 = "ff6d34d2c709607e4d44e1cdf6541a17369808f4f0c2903777076c5015b2eafc"

#: The robust residual (``ppo_robust.zip``, :func:`load_robust_policy`): None until its model is trained on the
#: final in-hop controller and committed (``configs/ppo_robust.yaml``; :data:`ROBUST_TRAINING_COMMAND`); then
#: its SHA-256 goes here, and only that file loads.
SHIPPED_ROBUST_SHA256: str | None = None
#: How the robust model is made (the message of :class:`ModelNotShippedError` names it).
ROBUST_TRAINING_COMMAND = (
    "slip-bench train --config configs/ppo_robust.yaml --seeds 5 --out runs/ppo_robust, then copy the chosen "
    "seed's best/best_model.zip to agents/pretrained/ppo_robust.zip and its final_model.yaml to "
    "agents/pretrained/ppo_robust.yaml, and record the zip's SHA-256 as "
    "agents.residual_policy.SHIPPED_ROBUST_SHA256 (docs/robust_track.md)"
)

#: Policy name -> (file in ``agents/pretrained``, its committed SHA-256, None = not shipped yet): the zips that ship.
SHIPPED_MODELS: dict[str, tuple[str, str | None]] = {
    "ppo-residual": ("ppo_residual.zip", SHIPPED_MODEL_SHA256),
    "ppo-generalist": ("ppo_generalist.zip", SHIPPED_GENERALIST_SHA256),
    "ppo-robust": ("ppo_robust.zip", SHIPPED_ROBUST_SHA256),
}


class ModelNotShippedError(ConfigError, FileNotFoundError):
    """A registered policy's shipped model is not (yet) in ``agents/pretrained``: the message names the file and
    the command that trains it. A ``ValueError`` (bad input: ``slip-bench`` exits 2) and a ``FileNotFoundError``."""


def shipped_model_path(policy: str = "ppo-residual") -> Path:
    """The model zip that ships with the project for ``policy`` (``agents/pretrained/ppo_residual.zip``, ...)."""
    if policy not in SHIPPED_MODELS:
        raise ConfigError(f"{policy} has no shipped model: pass the model zip (--model)")
    return PRETRAINED_DIR / SHIPPED_MODELS[policy][0]


def check_shipped_model(path: Path, policy: str = "ppo-residual") -> None:
    """Raise ``ValueError`` unless ``path`` holds ``policy``'s shipped model's bytes (:data:`SHIPPED_MODELS`)."""
    expected = SHIPPED_MODELS[policy][1]
    if expected is None:
        raise ValueError(
            f"{path} is there, but no SHA-256 of a shipped {policy} model is committed, so it is not loaded (an "
            "SB3 zip can run code): pass it by its path if you trust it, or record its hash in "
            "agents.residual_policy.SHIPPED_MODELS"
        )
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    if digest != expected:
        raise ValueError(
            f"the shipped {policy} model {path} is not the committed file (SHA-256 {digest[:16]}..., expected "
            f"{expected[:16]}...); it is not loaded: an SB3 zip can run code. Pass a model you trust "
            "by its path instead"
        )


class HopFeaturePolicy(Policy):
    """A learned model as a policy, with the per-episode features of its recorded ``observation`` section
    (:class:`agents.hop_history.ObservationConfig`): ``features`` is their :class:`agents.hop_history.HopFeatures`
    (None when the section is off), fed each hop's ``info`` by :meth:`observe_hop`. :class:`ResidualPolicy` and
    :class:`agents.scratch.ScratchPolicy` build their model input with it (:func:`hop_features`,
    :func:`remember_hop`).
    """

    def _init_features(self, observation: ObservationConfig | None, inner_size: int) -> None:
        """Set ``observation`` (None: the defaults, off) and its features over a learner observation of
        ``inner_size`` elements."""
        self.observation = observation if observation is not None else ObservationConfig()
        self.features = HopFeatures(self.observation, inner_size) if self.observation.enabled else None
        self._awaiting_info = False

    def reset(self) -> None:
        if self.features is not None:
            self.features.reset()
        self._awaiting_info = False

    def observe_hop(self, info: dict[str, Any]) -> None:
        """Take the ``info`` of the hop just made (the controller quantities of ``observation``; else nothing)."""
        if self.features is not None:
            self.features.observe_info(info)
        self._awaiting_info = False


class ResidualPolicy(HopFeaturePolicy):
    """TMM plus a learned residual; ``predict`` takes the base env's observation.

    ``observation`` (the model's recorded :class:`agents.hop_history.ObservationConfig`): with a history or the
    controller quantities on, the policy builds the model's features as its training wrapper did
    (:class:`agents.hop_history.HopFeatures`); with the controller quantities it needs each hop's ``info``
    through :meth:`HopFeaturePolicy.observe_hop` (the evaluation's episode loop calls it), and :meth:`act`
    raises RuntimeError when a hop's was not given.
    """

    name = "ppo-residual"

    def __init__(self, model: Any, config: ResidualConfig, tmm: ClosedFormPolicy, normalize_observation: bool = True,
                 observation: ObservationConfig | None = None):
        self.model = model
        self.config = config
        self.tmm = tmm
        self.normalize_observation = normalize_observation
        self._init_features(observation, observation_size(config))

    def reset(self) -> None:
        self.tmm.reset()
        super().reset()

    @property
    def last_decision(self):
        """TMM's plan for the last hop (its desired stance time is what the residual corrects around)."""
        return self.tmm.last_decision

    def observed_robot(self) -> RobotConfig | None:
        """The robot the residual's observation carries: the one TMM plans for, or None without ``observe_robot``."""
        return self.tmm.robot if self.config.observe_robot else None

    def act(self, observation: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """TMM's action on the base env's ``observation`` corrected by the model's residual (float32 SI action)."""
        tmm_action = self.tmm.act(observation)
        inner = residual_observation(observation, tmm_action, self.normalize_observation, self.observed_robot())
        features = hop_features(self, inner)
        residual, _ = self.model.predict(features, deterministic=deterministic)
        residual = np.asarray(residual, dtype=np.float64).reshape(2)
        remember_hop(self, inner, residual)
        return residual_to_action(residual, tmm_action, self.config).astype(np.float32)


def hop_features(policy: Any, inner: np.ndarray) -> np.ndarray:
    """``policy``'s model input at this apex from its learner observation ``inner`` (its ``features``, when any).

    Raises RuntimeError when the policy reads each hop's ``info`` and the last hop's was not given.
    """
    if policy.features is None:
        return inner
    if policy._awaiting_info:
        raise RuntimeError(
            f"{policy.name}'s model sees the controller's floor estimate or touchdown timing (its observation "
            "section): call policy.observe_hop(info) with each env.step's info before the next action "
            "(evaluation.shared.episode.run_episode does)"
        )
    return policy.features.features(inner)


def remember_hop(policy: Any, inner: np.ndarray, action: np.ndarray) -> None:
    """Record this apex's learner observation and the model's action in ``policy``'s features, when any."""
    if policy.features is not None:
        policy.features.record(inner, action)
        policy._awaiting_info = policy.observation.needs_info


def _recorded_learner(path: Path) -> tuple[ResidualConfig, str]:
    """The residual config and algorithm a model was trained with: inside its zip, else the residual section
    of ``<stem>.yaml`` beside it (PPO), else the defaults (PPO)."""
    from agents.config import zip_config

    inside = zip_config(path) if zipfile.is_zipfile(path) else None
    if inside is not None:
        return inside.residual, inside.learner.algorithm
    return _sidecar_residual(path), "ppo"


def recorded_observation(path: Path) -> ObservationConfig:
    """The ``observation`` section a model was trained with (inside its zip; the defaults, off, for a zip
    without a recorded config or without that section: every model trained before it existed)."""
    from agents.config import zip_config

    inside = zip_config(path) if zipfile.is_zipfile(path) else None
    return inside.observation if inside is not None else ObservationConfig()


def _recorded_action(path: Path) -> str:
    from agents.config import zip_config

    inside = zip_config(path) if zipfile.is_zipfile(path) else None
    return inside.learner.action if inside is not None else "residual"


def _sidecar_residual(path: Path) -> ResidualConfig:
    config_path = path.with_suffix(".yaml")
    residual = ResidualConfig()
    if config_path.is_file():
        section = load_yaml(config_path).get("residual")
        if section is not None:
            residual = from_mapping(ResidualConfig, without_retired_keys(section, str(config_path)),
                                    str(config_path), ("residual",))
    return residual


def load_residual_policy(
    model_path: str | Path | None = None, env: Any = None, gains: PolicyConfig | None = None
) -> ResidualPolicy:
    """Load a trained residual model (default: the shipped one, checked by its hash) with its residual config.

    Only the zip the caller names, or the shipped one when it is byte for byte the committed file, is
    loaded: SB3 zips are pickles and can carry code (:func:`check_shipped_model`).

    The config is the one saved inside the zip by ``slip-bench train``, else the ``residual`` section of
    ``<model stem>.yaml`` next to the zip (models saved before the config went into the zip). The
    algorithm (PPO or SAC) is the recorded ``learner.algorithm`` (PPO for a zip without one). The
    policy commands SI actions: an ``env`` with another action space raises ``ValueError``.
    """
    path = Path(model_path) if model_path is not None else shipped_model_path()
    return _load(path, model_path is None, env, gains, "ppo-residual")


def load_generalist_policy(
    model_path: str | Path | None = None, env: Any = None, gains: PolicyConfig | None = None
) -> ResidualPolicy:
    """Load a robot-aware residual (default: the shipped ``ppo_generalist.zip``, checked by its hash).

    As :func:`load_residual_policy`; the model must have been trained with ``residual.observe_robot``
    (it sees the robot it drives, which it reads from ``env`` as TMM does), else ``ValueError``.
    """
    path = Path(model_path) if model_path is not None else shipped_model_path("ppo-generalist")
    policy = _load(path, model_path is None, env, gains, "ppo-generalist")
    if not policy.config.observe_robot:
        raise ValueError(f"{path} is not a robot-aware residual (its residual.observe_robot is false); "
                         "load it as ppo-residual")
    policy.name = "ppo-generalist"
    return policy


def _load(path: Path, shipped: bool, env: Any, gains: PolicyConfig | None, policy_name: str) -> ResidualPolicy:
    from agents.learners import algorithm_class

    if env is not None:
        require_si_actions(env, "the residual policy")
    if not path.is_file():
        raise ConfigError(
            f"residual model not found: {path}; train one with `slip-bench train` or pass its path"
        )
    if shipped:
        check_shipped_model(path, policy_name)
    config, algorithm = _recorded_learner(path)  # a YAML member of the zip, read without unpickling
    if _recorded_action(path) != "residual":
        raise ValueError(f"{path} was trained from scratch (learner.action: scratch): load it as ppo-scratch")
    observation = recorded_observation(path)
    robot, strategy = env_robot_and_strategy(env)
    tmm = ClosedFormPolicy("tmm", robot=robot, strategy=strategy, gains=gains)
    model = algorithm_class(algorithm).load(path, device="cpu")
    policy = ResidualPolicy(model, config, tmm, observation=observation)
    policy.name = f"{algorithm}-residual"
    return policy


def load_sac_residual_policy(
    model_path: str | Path | None = None, env: Any = None, gains: PolicyConfig | None = None
) -> ResidualPolicy:
    """A SAC residual model zip the caller named (there is no shipped one: an SB3 zip may carry pickled
    code, so only a named file is loaded)."""
    if model_path is None:
        raise ConfigError("sac-residual has no shipped model: pass the model zip (--model)")
    return load_residual_policy(model_path, env=env, gains=gains)


def load_robust_policy(
    model_path: str | Path | None = None, env: Any = None, gains: PolicyConfig | None = None
) -> ResidualPolicy:
    """The residual trained under randomisation (``configs/ppo_robust.yaml``, :mod:`agents.randomization`), with
    the history and controller quantities its recorded ``observation`` section asks for.

    Default: the shipped ``agents/pretrained/ppo_robust.zip``, loaded only if its SHA-256 is the committed
    :data:`SHIPPED_ROBUST_SHA256`; until that model is trained and committed, :class:`ModelNotShippedError`
    names the missing file and :data:`ROBUST_TRAINING_COMMAND`. A ``model_path`` the caller names is loaded as
    ``ppo-residual`` loads one. It drives a plain ``SlipHopper-v0`` (SI actions), disturbances on or off.
    """
    if model_path is None:
        path = shipped_model_path("ppo-robust")
        if not path.is_file():
            raise ModelNotShippedError(
                f"ppo-robust has no shipped model yet: {path} does not exist. Train it with "
                f"{ROBUST_TRAINING_COMMAND}; or pass a model zip by its path (--model)"
            )
    else:
        path = Path(model_path)
    policy = _load(path, model_path is None, env, gains, "ppo-robust")
    policy.name = "ppo-robust"
    return policy
