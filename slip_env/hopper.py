"""``SlipHopper-v0``, a planar MuJoCo one-legged SLIP hopper whose action, once per hop, is the leg stiffness and
the touchdown angle: :class:`SlipHopperEnv`, the Gymnasium surface over a module a job (:mod:`slip_env.actions`,
:mod:`slip_env.observation`, :mod:`slip_env.rewards`, :mod:`slip_env.info`, :mod:`slip_env.episode`,
:mod:`slip_env.hop_disturbance`, :mod:`slip_env.rendering` and the hop, :mod:`slip_env.simulation`)."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

from slip_common.deprecation import moved_names
from slip_env import info, validation
from slip_env.actions import ACTION_NAMES, SI_ACTION_CHECKER_WARNINGS, ActionMap
from slip_env.apex_target import apex_height_target_m
from slip_env.config import load_hopper_config
from slip_env.display import RENDER_MODES, require_window_for_human_render
from slip_env.disturbances import DisturbanceDraws
from slip_env.episode import EnvSnapshot, EpisodeStart, EpisodeState, ResetRequest
from slip_env.hop_disturbance import next_hop_disturbance
from slip_env.observation import OBSERVATION_BOUND_CHECKER_WARNINGS, apex_observations, observation_space
from slip_env.profiles import ConstantProfile, SpeedProfile
from slip_env.rendering import HopRenderer
from slip_env.rewards import RewardSettings, hop_rewards
from slip_env.scenery import LANDING_MARKS
from slip_env.simulation import HopCommand, HopSimulator
from slip_model import observation as obs_layout
from slip_model.params import RobotConfig, StrategyConfig
from slip_model.strategy import theta_max_schedule

#: Messages of the Gymnasium and SB3 env checkers that this env earns on purpose (see "Checker warnings" in
#: :class:`SlipHopperEnv`): the SI action space's (in the default SI action mode only) and the observation's.
DELIBERATE_CHECKER_WARNINGS = (*SI_ACTION_CHECKER_WARNINGS, *OBSERVATION_BOUND_CHECKER_WARNINGS)


class SlipHopperEnv(gym.Env):
    """
    ## Description
    A planar one-legged hopper after the ADAMS co-simulation of the triangle-motion-model paper: a
    30 kg body (sliding in x and z, pitching about y), a thigh on a hip hinge at the body's centre
    of mass and a shank on a prismatic joint whose spring is MuJoCo's joint spring, leg rest length
    0.6 m (hip to foot contact), body : leg mass 20 : 1, friction 0.75, prismatic damping 10 N s/m,
    hip damping 1e-6 N m s/deg (all in ``configs/hopper.yaml``, overridable by keyword).

    **One step is one hop, apex to apex.** At the apex the agent picks the leg stiffness and the
    touchdown angle; the in-hop three-part controller (:mod:`slip_env.controller`) then swings the
    leg to that angle (absolute, whatever the body pitch) with the foot retracted, lands, holds the
    body pitch in stance with a hip torque, pushes along the leg while it rebounds to give back the
    energy lost (holding the apex at ``h*(v) = max(apex_height_target_m, L0 + (apex_descent_ratio v)^2 /
    (2 g))`` at the target speed ``v``: 0.7 m to 4.7 m/s, 1.63 m at 15 m/s), and the step returns at the
    next apex. The spring-mass stance is checked against the exact SLIP integrator by ``tests/test_env_physics.py``.

    ## Action Space
    ``Box(float32, (2,))`` in SI units by default (the table below), which is what the analytic
    policies of :mod:`baselines.policies` speak. With ``normalize_actions=True`` it is
    ``Box(-1, 1, (2,), float32)`` instead, mapped affinely onto the same SI bounds (``-1`` -> the
    minimum, ``+1`` -> the maximum, as ``gymnasium.wrappers.RescaleAction`` would map it), for
    learners whose Gaussian policy assumes a unit-scale action (PPO, A2C); ``info`` reports SI values
    in either mode (``stiffness``, ``commanded_touchdown_angle``).
    :meth:`~slip_env.hopper.SlipHopperEnv.action_to_si` and :meth:`~slip_env.hopper.SlipHopperEnv.action_from_si`
    convert. A non-finite value, a wrong shape or a non-real dtype (bool, complex, string, object) raises
    :class:`slip_env.validation.InvalidInputError` (a ``ValueError``) naming the element.

    Out-of-bounds values are clipped to the action space and ``info["action_clipped"]`` is True. It
    sees only the clipping this env does: an action already clipped upstream reaches the env in
    bounds and reads False. That includes stable-baselines3's on-policy algorithms (PPO and A2C clip
    their Gaussian samples to the action space before ``step``), SAC/TD3 (squashed, never outside),
    Gymnasium's ``ClipAction`` wrapper (CleanRL's stack) and the residual wrapper's own clip of the
    residual to [-1, 1] (it reports that as ``info["residual_clipped"]``; ``action_clipped`` then tells
    whether TMM plus the residual left the SI bounds). The evaluation counts the clipped hops of a run
    (``action_clipped_hops`` in ``metrics.json``).

    | Num | Action          | Control min | Control max | Unit | Meaning                                         |
    |-----|-----------------|-------------|-------------|------|-------------------------------------------------|
    | 0   | stiffness       | 1e3         | 1e5         | N/m  | leg spring stiffness for this hop's stance      |
    | 1   | touchdown_angle | 0.0         | 0.7         | rad  | leg angle behind the vertical at touchdown      |

    (bounds: ``stiffness_min_n_per_m`` .. ``stiffness_max_n_per_m``, ``touchdown_angle_min_rad``
    .. ``touchdown_angle_max_rad``; the HMM asks ~6e4 N/m at 8 m/s with a 70 ms stance.)

    ## Observation Space
    ``Box(float32, (10,))``, taken at the apex. The layout (index, name, unit, meaning) has one table,
    in :mod:`slip_model.observation` (``OBSERVATION_NAMES`` in order: the apex's forward speed and height,
    the coming hop's target speed, the last stance's time and angles, body pitch and its rate, the
    predicted and the last touchdown vertical speed), shared by the env and every policy.

    ## Rewards
    Per hop, with ``u`` the forward speed at the new apex, ``v`` the target of the hop just made,
    ``h`` the new apex height; each term is in ``info`` under its name. The default weights
    (``configs/hopper.yaml``): speed 1.0 (scale 0.5 m/s), sweep 0.5, height 0.2 (scale 0.05 m), alive
    0.1, termination penalty 10, energy 0; an episode is truncated after ``max_hops`` = 1000 hops.

    - ``reward_speed = reward_speed_weight * exp(-((u - v) / reward_speed_scale_m_per_s)^2)``:
      speed tracking.
    - ``reward_sweep = reward_sweep_weight * clip(sweep_angle / (2 theta_max(v)), 0, 1)``: use of
      the sweep the paper allows at that speed (``theta_max`` 15 deg at 1 m/s rising to 30 deg by
      3 m/s, from the ``strategy`` section, ``configs/paper.yaml``).
    - ``reward_height = reward_height_weight * exp(-((h - h*(v)) / reward_height_scale_m)^2)``.
    - ``reward_alive = reward_alive_weight`` for a hop that did not end the episode.
    - ``reward_termination = -termination_penalty`` on a terminating hop, else 0.
    - ``reward_energy = -energy_cost_weight * (leg_positive_work_j + hip_positive_work_j) / (m g L0)``
      (``m`` the whole robot's mass, ``L0`` the leg's rest length): the hop's positive actuator work in
      units of lifting the robot by one leg length (the per-hop integral of MuJoCo Playground's
      actuator-power penalties). Off by default (weight 0), so the reward is the other five terms.

    A terminated hop earns no speed, sweep, height or energy term. ``reward`` is the sum of the six.

    ## Starting State
    At a flight apex: body at the target height ``h*(v)`` of the first target speed, level and still in
    pitch, moving forward at the initial speed, leg at rest length aimed at the neutral-point angle
    ``min(asin(u Ts/(2 L0)), theta_max(u))`` (Ts = 0.2 s) and waiting ahead of it by the swing's retraction
    offset, as after the ascent of a hop. Without options the episode's target speed is uniform in
    [``target_speed_min_m_per_s``, ``target_speed_max_m_per_s``]. The initial speed is the first
    target plus uniform noise of ``+-initial_speed_noise_m_per_s`` (floored at 0) and the height
    gets ``+-initial_height_noise_m``, from the seed, whatever the options (set both to 0 for an
    exact start). ``reset(options=...)`` accepts ``target_speed`` (a constant target), or
    ``speed_profile`` (a :class:`slip_env.profiles.SpeedProfile`), and optionally
    ``initial_speed`` (exact, no noise), and ``ground_heights_m``, a scripted ground: a non-empty
    sequence whose element ``i`` is the floor height (m, about the nominal floor, within +-0.3 m) under
    landing ``i + 1``, the last one holding after the sequence ends (a curb: ``[0.0] * 8 + [-0.09]``;
    the random ground of ``terrain_step_std_m``, when on, is added to it). Speeds are real numbers in [0, 30] m/s
    (:data:`slip_env.validation.MAX_SPEED_M_PER_S`), a custom profile's values are checked per hop.

    ## Episode End
    ### Termination (``info["termination"]`` names it; None otherwise)
    <terminations>
    ### Truncation
    After ``max_hops`` hops, or at the end of a finite speed profile (``num_hops``).

    ## Info (per hop; SI units, angles in rad from the vertical; NaN for what a terminating hop did not reach)
    The hop's measurements (:data:`slip_env.hop_record.MEASUREMENTS`):

    <hop-measurements>

    and the env's own (:data:`~slip_env.info.ENV_INFO`):

    <env-info>

    ## Disturbances
    Section ``disturbances`` (:class:`~slip_env.disturbances.DisturbanceConfig`, also keywords), all off
    by default, drawn per hop from a generator seeded by ``reset(seed)``: the ground under each landing
    (the floor plane moved in MuJoCo at the apex; heights, falls and the observation are measured from the
    ground the hopper stands on), pushes (a force on the torso for one physics step inside the compiled
    hop loop), relative noise on the measured apex observation, and a spring and aim that differ from the
    command (the in-hop controller works with the realised spring, the robot's own).

    ## Rendering
    Through Gymnasium's ``MujocoRenderer``, from the model's ``side_track`` camera (a side view 1.9 m out
    that follows the torso along x at a fixed height, so the ground stays still and the hop shows),
    ``render_width`` x ``render_height`` pixels. The floor MuJoCo collides with is one plane moved under
    each landing, so a rendering env draws the ground instead: a plain slab at each landing's floor height
    under its footfall (visual geoms only, :mod:`slip_env.scenery`; the plane itself is not drawn), the
    nominal floor ahead. Since a step is a whole hop:

    - ``"rgb_array"``: ``render()`` gives the frame of the present state (an apex); nothing is
      rendered during a hop, so the mode costs nothing until ``render()`` is called.
    - ``"rgb_array_list"``: frames are recorded at ``render_fps`` of simulated time, the reset's apex
      first, on one clock that runs on across hops; ``render()`` returns every frame since the last
      ``render()`` (or reset) and forgets them (the convention of Gymnasium's ``RenderCollection``):
      called after each step it gives that hop's motion, called at the end of an episode the whole
      episode, e.g. for ``gymnasium.utils.save_video.save_video(env.render(), folder,
      fps=env.metadata["render_fps"])``. Call it at least once per episode: the frames are kept
      until then. Gymnasium's ``RecordVideo`` keeps only the last frame of each step's list (one
      frame per hop); :class:`slip_env.wrappers.RecordHopVideo` records them all.
    - ``"human"``: the window is refreshed at ``render_fps`` of simulated time during the hop. Where no
      window can be opened (no ``DISPLAY`` / ``WAYLAND_DISPLAY`` on Linux, or ``MUJOCO_GL`` set to
      ``egl`` / ``osmesa``) the constructor raises :class:`slip_env.display.HumanRenderUnavailableError`
      (a ``ValueError``) instead of letting GLFW abort the process.

    Rendering never changes the simulation: the physics steps are the same in every mode (a snapshot of a
    rendering env restores only into a rendering one, as its model also holds the slabs).

    ## Checker warnings
    ``gymnasium.utils.env_checker.check_env`` and ``stable_baselines3.common.env_checker.check_env``
    pass with these warnings only, all deliberate (:data:`~slip_env.hopper.DELIBERATE_CHECKER_WARNINGS`): the
    observation bounds are infinite ("A Box observation space minimum value is -infinity", "A Box
    observation space maximum value is infinity"), because the observations are physical quantities
    with no hard bound; and, in the default SI action mode only, the action space is not normalised
    ("we recommend using a symmetric and normalized space", "We recommend you to use a symmetric and
    normalized Box action space"), because N/m and rad are what the analytic policies command
    (``normalize_actions=True`` or ``SlipHopperResidual-v0`` give a normalised one). The render check
    opens a window for ``"human"``, so a headless machine runs
    ``check_env(env.unwrapped, skip_render_check=True)``; the tests run Gymnasium's passive render checker
    on the off-screen modes instead.

    ## Arguments
    ``SlipHopperEnv(render_mode=None, config_path=None, normalize_actions=False, **overrides)``:
    ``render_mode`` one of :data:`~slip_env.display.RENDER_MODES` or None; ``normalize_actions`` a bool (see Action
    Space; anything else raises ``ValueError``); ``config_path`` is a YAML
    file with sections ``hopper``, ``controller``, ``env``, ``disturbances`` (default ``configs/hopper.yaml``;
    the env page, ``docs/env.md``, tables every keyword with its default, unit and range);
    ``overrides`` are ``section.key`` keys, the command line's syntax (``**{"env.max_hops": 50}``), or
    bare keys of exactly one section: :class:`~slip_env.config.HopperConfig` (e.g. ``mass_kg``,
    ``leg_rest_length_m``, ``friction_coefficient``, ``timestep_s``),
    :class:`~slip_env.config.ControllerConfig`, :class:`~slip_env.config.EnvConfig` (e.g. ``max_hops``,
    ``apex_height_target_m``, ``stiffness_max_n_per_m``), or ``strategy`` (a mapping or a
    :class:`~slip_model.params.StrategyConfig`; its default is ``configs/paper.yaml``'s); an unknown
    key or a bad value raises :class:`slip_common.config.ConfigError` naming it. Two keywords select a
    whole set-up: ``field_preset`` (``"field-mild"`` or ``"field-harsh"``, a named mix of the
    disturbances: :data:`slip_env.disturbances.FIELD_PRESETS`) and ``ground_preview=True``, a privileged
    reference for measurements only, whose controller plans each landing on the true floor
    (:class:`~slip_env.config.ControllerConfig`).

    ## Snapshots
    ``env.unwrapped.get_state()`` returns an opaque, picklable snapshot (:class:`~slip_env.episode.EnvSnapshot`) of
    everything the coming hops depend on: MuJoCo's whole ``mjData`` (copied with ``mj_copyData``), the
    model fields the in-hop controller and the ground write (leg spring, actuator gains and biases, spring
    rest position, floor position, timestep), the controller's and the hop loop's records, the episode's
    state (:class:`~slip_env.episode.EpisodeState`, ``env.unwrapped.episode``: hop index, last hop, speed
    profile, observations, scripted ground, the disturbance generator), the reset generator ``np_random``
    and a rendering env's frame clock and slabs. ``env.unwrapped.set_state(state)``
    restores it: the same actions then give the same hops, bit for bit (observation, reward, flags and
    info), in this env or in another built with the same arguments; the snapshot may be restored again.
    Why more than Gymnasium's ``set_state(qpos, qvel)``: a hop depends on the controller's memory and on
    the model fields it writes, which ``qpos`` and ``qvel`` do not hold. Rendering is not rewound (frames
    recorded by ``rgb_array_list`` stay recorded). A snapshot of another type, or from an env built with
    other arguments, raises ``ValueError`` naming ``state``.

    ## Version History
    - v0: initial version; ``normalize_actions``, ``render_mode="rgb_array_list"``, ``field_preset`` and
      ``ground_preview`` added without changing the defaults.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 30}

    def __init__(
        self,
        render_mode: str | None = None,
        config_path: str | Path | None = None,
        normalize_actions: bool = False,
        **overrides: Any,
    ) -> None:
        if not isinstance(normalize_actions, (bool, np.bool_)):
            raise ValueError(
                f"normalize_actions must be True or False, got {normalize_actions!r} "
                f"({type(normalize_actions).__name__})"
            )
        self.config = load_hopper_config(config_path, overrides)
        env_cfg = self.config.env
        self.metadata = {**type(self).metadata, "render_fps": env_cfg.render_fps}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        # Before any GLFW call: GLFW without a display aborts the process instead of raising.
        require_window_for_human_render(render_mode)
        self.render_mode = render_mode
        self.normalize_actions = bool(normalize_actions)
        # A rendering env draws each landing's floor (visual slabs, slip_env.scenery); the others build the
        # plain model, so their hops are untouched by construction.
        self.sim = HopSimulator(
            self.config.hopper, self.config.controller, env_cfg, LANDING_MARKS if render_mode is not None else 0
        )
        self.actions = ActionMap(env_cfg, self.normalize_actions)
        #: The SI action bounds [stiffness N/m, touchdown angle rad] (float32 values, as the SI space holds them).
        self.si_action_space = self.actions.si_space
        self.action_space = self.actions.space
        self.observation_space = observation_space()
        self.renderer = HopRenderer(self.sim, render_mode, env_cfg)
        #: What the coming hops depend on besides the simulator (:class:`~slip_env.episode.EpisodeState`).
        self.episode = EpisodeState(ConstantProfile(env_cfg.target_speed_min_m_per_s))
        self._rewards = RewardSettings.of(env_cfg)

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        request = ResetRequest.of(seed, options)  # every option checked, by name, before anything changes
        super().reset(seed=request.seed)
        start = EpisodeStart.draw(self.np_random, self.config, request)
        self.sim.reset_to_apex(start.height_m, start.initial_speed_m_per_s, -start.leg_angle_rad,
                               start.stiffness_n_per_m)
        # The disturbances' own generator, seeded from the reset generator after the start's draws and
        # only when a disturbance is on: with all off the env draws from the reset generator alone.
        disturbances, draws = self.config.disturbances, None
        if disturbances.any_on:
            draws = DisturbanceDraws(disturbances, np.random.default_rng(int(self.np_random.integers(2**63))))
        self.episode = EpisodeState.begin(start, self.config, request.scripted_ground, draws)
        self._observe(start.target_speed_m_per_s)
        self.renderer.reset()
        reset_info = {"target_speed": start.target_speed_m_per_s, "initial_speed": start.initial_speed_m_per_s}
        return self.episode.observation.copy(), reset_info

    def step(self, action):
        raw = validation.action_vector(action, ACTION_NAMES)
        episode, cfg = self.episode, self.config.env
        # This hop's target and the next one's are read before the hop: a custom profile's bad value fails by
        # name before anything is simulated.
        target, next_target = episode.profile.target_speed(episode.hop), episode.profile.target_speed(episode.hop + 1)
        inside, action_clipped = self.actions.clip(raw)
        stiffness, touchdown_angle = self.actions.to_si(inside)
        disturbance = next_hop_disturbance(self.sim, episode, self.config.disturbances)
        frames = self.renderer.before_hop(touchdown_angle)
        # The robot's real spring and aim: its controller (the spring-cancelling servo included) works
        # with the realised spring, the policy and info keep the command.
        realised_stiffness = stiffness * disturbance.stiffness_factor
        height_target_m = apex_height_target_m(cfg, self.config.hopper, target)
        apex_height_error_m = height_target_m - float(episode.exact_observation[obs_layout.APEX_HEIGHT])
        command = HopCommand(realised_stiffness, touchdown_angle + disturbance.touchdown_angle_error_rad,
                             apex_height_error_m, disturbance.push_delay_s, disturbance.push_impulse_n_s)
        start_s, hop_index = float(self.sim.data.time), episode.hop
        hop = self.sim.run_hop(command, frames)
        episode.finish_hop(hop, float(self.sim.data.time) - start_s)
        rewards = hop_rewards(self._rewards, hop, target, height_target_m, theta_max_schedule(
            target, self.config.strategy), self.sim.weight_n * self.config.hopper.leg_rest_length_m)
        if hop.termination != "unstable" and self.sim.state_is_finite():  # a diverged state may be huge, though finite
            self._observe(next_target)
        step_info = info.step_info(
            hop, self.sim, rewards, hop=hop_index, target_speed=target, stiffness=stiffness,
            commanded_touchdown_angle=touchdown_angle, action_clipped=action_clipped,
            realised_stiffness=realised_stiffness, touchdown_angle_error_rad=disturbance.touchdown_angle_error_rad,
        )
        if self.render_mode == "human":
            self.render()
        terminated = hop.termination is not None
        truncated = not terminated and episode.truncated(cfg.max_hops)
        return episode.observation.copy(), float(sum(rewards.values())), terminated, truncated, step_info

    def get_state(self) -> EnvSnapshot:
        """An opaque, picklable snapshot of everything the coming hops depend on (class docstring,
        Snapshots); this env is not changed."""
        return EnvSnapshot(
            config=copy.deepcopy(self.config),
            normalize_actions=self.normalize_actions,
            sim=self.sim.get_state(),
            episode=copy.deepcopy(self.episode),
            reset_generator=copy.deepcopy((self._np_random, self._np_random_seed)),
            scene=self.renderer.get_state(),
        )

    def set_state(self, state: EnvSnapshot) -> None:
        """Restore a :meth:`get_state` snapshot of an env built with the same arguments (class docstring,
        Snapshots); the snapshot is left as it was, for restoring again.

        Raises:
            ValueError: ``state`` is not an :class:`~slip_env.episode.EnvSnapshot`, or comes from an env of
                another config or action mode (its hops would not be this env's).
        """
        if not isinstance(state, EnvSnapshot):
            raise validation.InvalidInputError(
                "state", f"must be a snapshot from SlipHopperEnv.get_state(), got {type(state).__name__}"
            )
        if state.normalize_actions != self.normalize_actions or state.config != self.config:
            raise validation.InvalidInputError(
                "state", "comes from an env built with other arguments (config or normalize_actions); a snapshot "
                "restores only into an env built like the one that took it"
            )
        if state.sim.model_fields["geom_pos"].shape != self.sim.model.geom_pos.shape:
            raise validation.InvalidInputError(
                "state", "comes from an env that renders (or one that does not) and this env does not (or does): "
                "a rendering env's model also holds the landing slabs; build both with or without a render_mode"
            )
        self.sim.set_state(state.sim)
        self.episode = copy.deepcopy(state.episode)
        self._np_random, self._np_random_seed = copy.deepcopy(state.reset_generator)
        self.renderer.set_state(state.scene)

    def render(self) -> np.ndarray | list[np.ndarray] | None:
        """``rgb_array``: the present frame; ``rgb_array_list``: the frames since the last call (then
        forgotten); ``human``: refresh the window (None). See the class docstring, Rendering."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array', 'rgb_array_list' or 'human'."
            )
            return None
        return self.renderer.render()

    def action_to_si(self, action: np.ndarray) -> np.ndarray:
        """An action of this env's action space -> the SI action ``[stiffness N/m, touchdown angle rad]``
        (float64, within the SI bounds); the identity in the SI mode. Out-of-space values are clipped first."""
        inside, _ = self.actions.clip(np.asarray(action, dtype=np.float64).reshape(len(ACTION_NAMES)))
        return np.array(self.actions.to_si(inside), dtype=np.float64)

    def action_from_si(self, si_action: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`action_to_si`: an SI action (clipped to the SI bounds) -> this env's action
        (float32)."""
        return self.actions.from_si(si_action)

    def close(self) -> None:
        self.renderer.close()

    # --- properties -------------------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (as on Gymnasium's MuJoCo envs)."""
        return self.sim.model

    @property
    def data(self) -> mujoco.MjData:
        """The MuJoCo simulation state (as on Gymnasium's MuJoCo envs)."""
        return self.sim.data

    @property
    def mujoco_renderer(self) -> MujocoRenderer:
        """Gymnasium's renderer of the ``side_track`` camera (as on Gymnasium's MuJoCo envs)."""
        return self.renderer.mujoco_renderer

    @property
    def robot(self) -> RobotConfig:
        """The spring-mass runner an analytic policy should plan for.

        Its mass is the *sprung* mass, body plus thigh (the shank stops at touchdown), so that the
        SLIP point mass carries what the spring actually carries.
        """
        hopper = self.config.hopper
        return RobotConfig(hopper.sprung_mass_kg, hopper.leg_rest_length_m, hopper.gravity_m_per_s2)

    @property
    def strategy(self) -> StrategyConfig:
        """The touchdown strategy (theta_max schedule, stance times) this env rewards sweep against."""
        return self.config.strategy

    @property
    def profile(self) -> SpeedProfile:
        """The speed profile of the current episode."""
        return self.episode.profile

    def _observe(self, target_speed: float) -> None:
        """Take the apex observation, the exact one and the policy's, for a coming hop of ``target_speed``."""
        episode = self.episode
        episode.observation, episode.exact_observation = apex_observations(
            self.sim, self.config.hopper, target_speed, episode.last, episode.draws
        )


SlipHopperEnv.__doc__ = info.documented(SlipHopperEnv.__doc__ or "")

#: Names that moved out of this module (slip_common.deprecation): each warns and is found in its new home.
__getattr__ = moved_names(
    __name__,
    {
        "ENV_INFO": "slip_env.info",
        "INFO_NAMES": "slip_env.info",
        "InfoEntry": "slip_env.info",
        "TERMINATIONS": "slip_env.info",
        "RESET_OPTIONS": "slip_env.episode",
        "IN_HOP_RENDER_MODES": "slip_env.display",
        "CAMERA_HEIGHT_M": "slip_env.rendering",
        "CONTACT_FORCE_M_PER_BODY_WEIGHT": "slip_env.rendering",
    },
    retired={
        "SNAPSHOT_ATTRIBUTES": (
            ("_hop", "_last", "_profile", "_observation", "_clean_observation", "_expected_hop_s", "_scripted_ground",
             "_draws", "_np_random", "_np_random_seed", "_next_frame_time", "_marks"),
            "a snapshot copies the episode state whole (slip_env.episode.EpisodeState)",
        ),
        "FRAME_CLOCK_TICK_S": (1e-3, "a hop stops at the renderer's own frame clock (slip_env.rendering)"),
    },
)
