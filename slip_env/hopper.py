"""``SlipHopper-v0``: a planar MuJoCo one-legged SLIP hopper whose action, once per hop, is the leg
stiffness and the touchdown angle."""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

from slip_env import hop_record, validation
from slip_env.config import load_hopper_config
from slip_env.display import require_window_for_human_render
from slip_env.disturbances import NO_DISTURBANCE, DisturbanceDraws, HopDisturbance
from slip_env.hop_record import HopMeasurement
from slip_env.profiles import ConstantProfile, SpeedProfile, checked_profile
from slip_env.scenery import LANDING_MARKS, LandingMarks, predicted_footfall_x_m
from slip_env.simulation import HopCommand, HopSimulator, SimulatorSnapshot
from slip_model import observation as obs_layout
from slip_model.params import RobotConfig, StrategyConfig
from slip_model.strategy import start_pose, theta_max_schedule

ACTION_NAMES = ("stiffness", "touchdown_angle")
#: The render modes the env takes (``render_mode`` is one of these or None).
RENDER_MODES = ("human", "rgb_array", "rgb_array_list")
#: The modes that need frames during a hop (``rgb_array`` renders only when :meth:`SlipHopperEnv.render` is called).
IN_HOP_RENDER_MODES = ("human", "rgb_array_list")
#: Height (m, world frame) of the ``side_track`` camera in every mode: about the middle of the view from
#: the floor to a 0.7 m apex, a fixed height so the floor stays still in the frame.
CAMERA_HEIGHT_M = 0.6
#: Length (m) of the drawn ground force per body weight: a stance's 2-3 body weights reach up to the torso.
CONTACT_FORCE_M_PER_BODY_WEIGHT = 0.2
#: Messages of the Gymnasium and SB3 env checkers that this env earns on purpose (see "Checker warnings" in
#: :class:`SlipHopperEnv`); the first two only in the default SI action mode.
DELIBERATE_CHECKER_WARNINGS = (
    "we recommend using a symmetric and normalized space",
    "We recommend you to use a symmetric and normalized Box action space",
    "A Box observation space minimum value is -infinity",
    "A Box observation space maximum value is infinity",
)
RESET_OPTIONS = ("target_speed", "speed_profile", "initial_speed", "ground_heights_m")
#: The names ``info["termination"]`` takes (declared in :data:`slip_env.hop_record.TERMINATIONS`).
TERMINATIONS = tuple(t.name for t in hop_record.TERMINATIONS)


class InfoEntry(NamedTuple):
    """One ``info`` entry the env adds to the hop's measurements: its key, unit and meaning.

    Attributes:
        name: the ``info`` key.
        unit: its unit (``""`` for none).
        doc: what it means.
    """

    name: str
    unit: str
    doc: str


#: The env's own ``info`` entries, in order, beside the hop's measurements (:data:`INFO_NAMES`).
ENV_INFO: tuple[InfoEntry, ...] = (
    InfoEntry("hop", "count", "index of the hop just made"),
    InfoEntry("time", "s", "simulated, at the new apex"),
    InfoEntry("sweep_angle", "rad", "touchdown + liftoff angle"),
    InfoEntry("asymmetry", "rad", "liftoff - touchdown angle"),
    InfoEntry("target_speed", "m/s", "of the hop just made"),
    InfoEntry("stiffness", "N/m", "the commanded spring (after clipping; ``realised_stiffness`` is the one MuJoCo "
              "integrated)"),
    InfoEntry("commanded_touchdown_angle", "rad", "the action after clipping, in SI whatever the action mode"),
    InfoEntry("action_clipped", "bool", "this env clipped the action (see Action Space)"),
    InfoEntry("reward_speed", "reward", "the speed-tracking reward term (Rewards)"),
    InfoEntry("reward_sweep", "reward", "the sweep-use reward term"),
    InfoEntry("reward_height", "reward", "the apex-height reward term"),
    InfoEntry("reward_alive", "reward", "the alive reward term"),
    InfoEntry("reward_termination", "reward", "minus the termination penalty on a terminating hop, else 0"),
    InfoEntry("reward_energy", "reward", "minus the energy cost of the hop (0 with the default energy_cost_weight)"),
    InfoEntry("x_position", "m", "of the body at the new apex"),
    InfoEntry("body_pitch", "rad", "at the new apex"),
    InfoEntry("ground_height_m", "m", "the floor this hop landed on (slip_env.disturbances; 0 when off)"),
    InfoEntry("realised_stiffness", "N/m", "the spring MuJoCo integrated (the command times the spring error)"),
    InfoEntry("touchdown_angle_error_rad", "rad", "the aim's offset from the command (0 when off)"),
)
#: Every ``info`` key of a step, in order: the hop's measurements, then :data:`~slip_env.hopper.ENV_INFO`.
INFO_NAMES: tuple[str, ...] = (*hop_record.MEASUREMENT_NAMES, *(e.name for e in ENV_INFO))


@dataclasses.dataclass(frozen=True)
class EnvSnapshot:
    """An opaque, picklable copy of everything the next hops of a :class:`SlipHopperEnv` depend on
    (:meth:`SlipHopperEnv.get_state`); restore it with :meth:`SlipHopperEnv.set_state`.

    Fields are private to the env and may change between versions; ``config`` and
    ``normalize_actions`` identify the env it came from (a snapshot fits envs built with the same ones).
    """

    config: Any
    normalize_actions: bool
    sim: SimulatorSnapshot
    python_state: dict[str, Any]


#: The env's own attributes a snapshot deep-copies: the episode's progress, records and generators.
SNAPSHOT_ATTRIBUTES: tuple[str, ...] = (
    "_hop",
    "_last",
    "_profile",
    "_observation",
    "_clean_observation",
    "_expected_hop_s",
    "_scripted_ground",
    "_draws",
    "_np_random",
    "_np_random_seed",
    "next_frame_s",
    "_marks",
)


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
    energy lost (holding the apex height at ``apex_height_target_m``), and the step returns at the
    next apex. The spring-mass stance is checked against the exact SLIP integrator of
    :mod:`slip_model.stance` by ``tests/test_env_physics.py``.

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
    - ``reward_height = reward_height_weight * exp(-((h - apex_height_target_m) / reward_height_scale_m)^2)``.
    - ``reward_alive = reward_alive_weight`` for a hop that did not end the episode.
    - ``reward_termination = -termination_penalty`` on a terminating hop, else 0.
    - ``reward_energy = -energy_cost_weight * (leg_positive_work_j + hip_positive_work_j) / (m g L0)``
      (``m`` the whole robot's mass, ``L0`` the leg's rest length): the hop's positive actuator work in
      units of lifting the robot by one leg length, the per-hop integral of the actuator-power
      penalties of MuJoCo Playground's locomotion envs; finite whatever the hop's travel, unlike the
      cost of transport. Off by default (weight 0), so the reward is the other five terms.

    A terminated hop earns no speed, sweep, height or energy term. ``reward`` is the sum of the six.

    ## Starting State
    At a flight apex: body at ``apex_height_target_m``, level and still in pitch, moving forward at
    the initial speed, leg at rest length aimed at the neutral-point angle ``min(asin(u Ts/(2 L0)),
    theta_max(u))`` (Ts = 0.2 s) and waiting ahead of it by the swing's retraction offset, as after
    the ascent of a hop. Without options the episode's target speed is uniform in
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

    and the env's own (:data:`~slip_env.hopper.ENV_INFO`):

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
    ``render_mode`` one of :data:`~slip_env.hopper.RENDER_MODES` or None; ``normalize_actions`` a bool (see Action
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
    ``env.unwrapped.get_state()`` returns an opaque, picklable snapshot (:class:`~slip_env.hopper.EnvSnapshot`) of
    everything the coming hops depend on: MuJoCo's whole ``mjData`` (copied with ``mj_copyData``), the
    model fields the in-hop controller and the ground write (leg spring, actuator gains and biases, spring
    rest position, floor position, timestep), the controller's and the hop loop's records, and the
    episode's Python state (hop index, last hop, speed profile, observations, scripted ground, the
    disturbance generator and the reset generator ``np_random``). ``env.unwrapped.set_state(state)``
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
        self._marks = LandingMarks.of(self.sim.model)
        #: The SI action bounds [stiffness N/m, touchdown angle rad] (float32 values, as the SI space holds them).
        self.si_action_space = spaces.Box(
            low=np.array([env_cfg.stiffness_min_n_per_m, env_cfg.touchdown_angle_min_rad], dtype=np.float32),
            high=np.array([env_cfg.stiffness_max_n_per_m, env_cfg.touchdown_angle_max_rad], dtype=np.float32),
            dtype=np.float32,
        )
        self._si_low = self.si_action_space.low.astype(np.float64)
        self._si_high = self.si_action_space.high.astype(np.float64)
        if self.normalize_actions:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(len(ACTION_NAMES),), dtype=np.float32)
        else:
            self.action_space = spaces.Box(self.si_action_space.low, self.si_action_space.high, dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(obs_layout.OBSERVATION_SIZE,), dtype=np.float32)
        self.mujoco_renderer = self._make_renderer()
        self._frames: list[np.ndarray] = []
        #: The frame clock (``slip_env.simulation.FrameClock``): the next frame's time, MuJoCo's clock;
        #: one clock of ``1 / render_fps`` that runs on across hops, so an episode of ``S`` simulated seconds gets
        #: ``1 + floor(S * render_fps)`` frames (to within one physics step), whatever the hop durations.
        self.next_frame_s = math.inf
        self._profile: SpeedProfile = ConstantProfile(env_cfg.target_speed_min_m_per_s)
        self._hop = 0
        self._last = HopMeasurement()
        self._observation = np.zeros(obs_layout.OBSERVATION_SIZE, dtype=np.float32)
        #: The exact apex observation (what the in-hop controller's thrust law uses); ``_observation`` is
        #: what the policy sees (the same unless ``observation_noise_std`` > 0).
        self._clean_observation = self._observation
        self._draws: DisturbanceDraws | None = None
        self._expected_hop_s = 0.0
        #: The episode's scripted floor heights (m) under landings 1, 2, ... (``reset`` option
        #: ``ground_heights_m``; the last one holds after the sequence ends), None = the nominal floor.
        self._scripted_ground: tuple[float, ...] | None = None

    # --- gymnasium API ----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        # Every option is checked here, before anything changes, and fails by name (slip_env.validation).
        if seed is not None:
            seed = validation.integer(seed, "seed", 0)
        if options is not None and not isinstance(options, Mapping):
            raise validation.InvalidInputError("options", f"must be a dict or None, got {type(options).__name__}")
        options = dict(options or {})
        unknown = sorted(str(k) for k in set(options) - set(RESET_OPTIONS))
        if unknown:
            raise validation.InvalidInputError("options", f"has unknown key(s) {unknown}; known: {list(RESET_OPTIONS)}")
        if "speed_profile" in options and "target_speed" in options:
            raise validation.InvalidInputError("options", "may give target_speed or speed_profile, not both")
        if "speed_profile" in options:
            profile = checked_profile(options["speed_profile"])
        elif "target_speed" in options:
            profile = ConstantProfile(validation.speed(options["target_speed"], "reset option target_speed"))
        else:
            profile = None
        initial_speed = None
        if "initial_speed" in options:
            initial_speed = validation.speed(options["initial_speed"], "reset option initial_speed")
        scripted_ground = None
        if "ground_heights_m" in options:
            scripted_ground = validation.ground_heights(options["ground_heights_m"], "reset option ground_heights_m")
        if profile is not None:
            profile.target_speed(0)
        super().reset(seed=seed)
        self._scripted_ground = scripted_ground
        cfg = self.config.env
        if profile is None:
            profile = ConstantProfile(
                float(self.np_random.uniform(cfg.target_speed_min_m_per_s, cfg.target_speed_max_m_per_s))
            )
        self._profile = profile
        target = profile.target_speed(0)
        if initial_speed is None:
            noise = cfg.initial_speed_noise_m_per_s
            initial_speed = max(target + float(self.np_random.uniform(-noise, noise)), 0.0)
        # As in Gymnasium's MuJoCo envs the start is perturbed from the seed whatever the options, so
        # that seeds of an evaluation are distinct runs; the noise scales are config keys (0 = exact).
        height = cfg.apex_height_target_m
        height += float(self.np_random.uniform(-cfg.initial_height_noise_m, cfg.initial_height_noise_m))

        strategy = self.config.strategy
        robot = self.config.hopper
        leg_angle, stiffness = start_pose(initial_speed, robot.mass_kg, robot.leg_rest_length_m, strategy)
        stiffness = float(np.clip(stiffness, cfg.stiffness_min_n_per_m, cfg.stiffness_max_n_per_m))
        self.sim.reset_to_apex(height, initial_speed, -leg_angle, stiffness)
        if self._marks is not None:
            d = self.sim.data
            self._marks.reset(self.sim.model, d, float(d.qpos[self.sim.ids.qpos_x]), self.sim.ground_height_m)
        # The disturbances' own generator, seeded from the reset generator after the start's draws and
        # only when a disturbance is on: with all off the env draws what it always drew.
        disturbances = self.config.disturbances
        self._draws = (
            DisturbanceDraws(disturbances, np.random.default_rng(int(self.np_random.integers(2**63))))
            if disturbances.any_on
            else None
        )
        # A push moment is uniform over the hop's expected duration: the last hop's, and for the first
        # the ballistic flight from this apex to a touchdown at the start angle and back, plus a stance.
        drop = max(height - robot.leg_rest_length_m * math.cos(leg_angle), 0.0)
        self._expected_hop_s = 2.0 * math.sqrt(2.0 * drop / robot.gravity_m_per_s2) + strategy.stance_time_specified_s
        self._hop = 0
        vy = obs_layout.touchdown_vertical_speed(height, leg_angle, robot.leg_rest_length_m, robot.gravity_m_per_s2)
        self._last = HopMeasurement(
            stance_time=strategy.stance_time_specified_s,
            touchdown_angle=leg_angle,
            liftoff_angle=leg_angle,
            touchdown_vertical_speed=vy,
        )
        self._observe_apex()
        self._frames = []
        if self.render_mode in IN_HOP_RENDER_MODES:
            self.next_frame_s = float(self.sim.data.time)
            self.on_frame()  # the reset's apex is the first frame
        return self._observation.copy(), {"target_speed": target, "initial_speed": initial_speed}

    def step(self, action):
        raw = validation.action_vector(action, ACTION_NAMES)
        # A custom profile's values for this hop and the next are checked before the hop is simulated.
        self._profile.target_speed(self._hop)
        self._profile.target_speed(self._hop + 1)
        inside = np.clip(raw, self.action_space.low.astype(np.float64), self.action_space.high.astype(np.float64))
        action_clipped = bool(np.any(inside != raw))
        applied = self.action_to_si(inside)
        stiffness, touchdown_angle = float(applied[0]), float(applied[1])

        cfg = self.config.env
        target = self._profile.target_speed(self._hop)
        apex_height = float(self._clean_observation[obs_layout.APEX_HEIGHT])
        disturbance = self._next_disturbance()
        if self._marks is not None:
            self._lay_coming_landing(touchdown_angle)
        # The robot's real spring and aim: its controller (the spring-cancelling servo included) works
        # with the realised spring, the policy and info keep the command.
        realised_stiffness = stiffness * disturbance.stiffness_factor
        start_time = float(self.sim.data.time)
        command = HopCommand(
            realised_stiffness,
            touchdown_angle + disturbance.touchdown_angle_error_rad,
            cfg.apex_height_target_m - apex_height,
            disturbance.push_delay_s,
            disturbance.push_impulse_n_s,
        )
        hop = self.sim.run_hop(command, self if self.render_mode in IN_HOP_RENDER_MODES else None)
        self._expected_hop_s = float(self.sim.data.time) - start_time
        terminated = hop.termination is not None
        rewards = self._reward_terms(hop, target)
        hop_index = self._hop
        self._hop += 1
        if not terminated:
            self._last = hop
        diverged = hop.termination == "unstable"
        if not diverged and self.sim.state_is_finite():  # a diverged state may be huge though finite
            self._observe_apex()
        truncated = not terminated and (
            self._hop >= cfg.max_hops or (self._profile.num_hops is not None and self._hop >= self._profile.num_hops)
        )
        info = self._info(hop, hop_index, target, stiffness, touchdown_angle, action_clipped, rewards)
        info.update(
            ground_height_m=self.sim.ground_height_m,
            realised_stiffness=realised_stiffness,
            touchdown_angle_error_rad=disturbance.touchdown_angle_error_rad,
        )
        _check_info(info)
        if diverged:
            info["x_position"] = info["body_pitch"] = math.nan
        if self.render_mode == "human":
            self.render()
        return self._observation.copy(), float(sum(rewards.values())), terminated, truncated, info

    def get_state(self) -> EnvSnapshot:
        """An opaque, picklable snapshot of everything the coming hops depend on (class docstring,
        Snapshots); this env is not changed."""
        return EnvSnapshot(
            config=copy.deepcopy(self.config),
            normalize_actions=self.normalize_actions,
            sim=self.sim.get_state(),
            python_state={name: copy.deepcopy(getattr(self, name)) for name in SNAPSHOT_ATTRIBUTES},
        )

    def set_state(self, state: EnvSnapshot) -> None:
        """Restore a :meth:`get_state` snapshot of an env built with the same arguments (class docstring,
        Snapshots); the snapshot is left as it was, for restoring again.

        Raises:
            ValueError: ``state`` is not an :class:`EnvSnapshot`, or comes from an env of another config
                or action mode (its hops would not be this env's).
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
        for name, value in state.python_state.items():
            setattr(self, name, copy.deepcopy(value))

    def render(self) -> np.ndarray | list[np.ndarray] | None:
        """``rgb_array``: the present frame; ``rgb_array_list``: the frames since the last call (then
        forgotten); ``human``: refresh the window (None). See the class docstring, Rendering."""
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; pass render_mode='rgb_array', 'rgb_array_list' or 'human'."
            )
            return None
        if self.render_mode == "rgb_array_list":
            frames, self._frames = self._frames, []
            return frames
        self._aim_camera()
        return self.mujoco_renderer.render(self.render_mode)

    def action_to_si(self, action: np.ndarray) -> np.ndarray:
        """An action of this env's action space -> the SI action ``[stiffness N/m, touchdown angle rad]``
        (float64, within the SI bounds); the identity in the SI mode. Out-of-space values are clipped first."""
        array = np.asarray(action, dtype=np.float64).reshape(len(ACTION_NAMES))
        if not self.normalize_actions:
            return np.clip(array, self._si_low, self._si_high)
        unit = np.clip(array, -1.0, 1.0)
        return np.clip(self._si_low + (unit + 1.0) * 0.5 * (self._si_high - self._si_low), self._si_low, self._si_high)

    def action_from_si(self, si_action: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`action_to_si`: an SI action (clipped to the SI bounds) -> this env's action
        (float32)."""
        array = np.clip(np.asarray(si_action, dtype=np.float64).reshape(len(ACTION_NAMES)), self._si_low, self._si_high)
        if self.normalize_actions:
            array = np.clip(2.0 * (array - self._si_low) / (self._si_high - self._si_low) - 1.0, -1.0, 1.0)
        return array.astype(np.float32)

    def close(self) -> None:
        if self.mujoco_renderer is not None:
            self.mujoco_renderer.close()

    # --- pickling: the renderer holds an OpenGL context; rebuild it instead -----------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["mujoco_renderer"] = None
        state["_frames"] = []
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.mujoco_renderer = self._make_renderer()

    # --- pieces ---------------------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (as on Gymnasium's MuJoCo envs)."""
        return self.sim.model

    @property
    def data(self) -> mujoco.MjData:
        """The MuJoCo simulation state (as on Gymnasium's MuJoCo envs)."""
        return self.sim.data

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
        return self._profile

    def _make_renderer(self) -> MujocoRenderer:
        """The renderer of the ``side_track`` camera, drawing the ground's force on the foot as an arrow
        (MuJoCo's contact-force flag; :data:`CONTACT_FORCE_M_PER_BODY_WEIGHT` long per body weight)."""
        cfg = self.config.env
        m = self.sim.model
        if self.render_mode is not None:
            # MuJoCo draws a force F as F * vis.map.force / stat.meanmass metres; a visual setting only.
            m.vis.map.force = CONTACT_FORCE_M_PER_BODY_WEIGHT * float(m.stat.meanmass) / self.sim.weight_n
            m.vis.scale.forcewidth = 0.06  # of the model's mean size: about the shank's width, both show
            m.vis.rgba.contactforce = (0.95, 0.2, 0.15, 0.9)  # red on the brown ground and grey leg
        return MujocoRenderer(
            m, self.sim.data, None, cfg.render_width, cfg.render_height, camera_name="side_track",
            visual_options={mujoco.mjtVisFlag.mjVIS_CONTACTFORCE: True},
        )

    def _lay_coming_landing(self, touchdown_angle_rad: float) -> None:
        """Draw the coming landing's slab at this apex, under the ballistic footfall of the commanded aim
        (:func:`slip_env.scenery.predicted_footfall_x_m`); the first frame in contact moves it under the foot."""
        sim, ids = self.sim, self.sim.ids
        d, robot = sim.data, self.config.hopper
        x = predicted_footfall_x_m(
            float(d.qpos[ids.qpos_x]), float(d.qpos[ids.qpos_z]), float(d.qvel[ids.dof_x]), sim.ground_height_m,
            robot.leg_rest_length_m, touchdown_angle_rad, robot.gravity_m_per_s2,
        )
        self._marks.coming(sim.model, d, x, sim.ground_height_m)

    def _aim_camera(self) -> None:
        """Put the ``side_track`` camera beside the torso at :data:`CAMERA_HEIGHT_M`, before a frame.

        Why: the model's camera tracks the centre of mass in height too, which holds the body still and
        makes the ground bob; a fixed height shows the hop. Only the camera's world position (a derived
        quantity the next physics step recomputes, read by nothing but the renderer) is written.
        """
        d, ids = self.sim.data, self.sim.ids
        d.cam_xpos[ids.camera, 0] = d.xpos[ids.torso_body, 0]
        d.cam_xpos[ids.camera, 2] = CAMERA_HEIGHT_M
        if self._marks is not None and not self._marks.touched and d.sensordata[ids.foot_contact_sensor] > 0:
            self._marks.touchdown(self.sim.model, d, float(d.geom_xpos[ids.foot_geom, 0]))

    def on_frame(self) -> None:
        """Render the frames the ``1 / render_fps`` frame clock has come to (called by the hop simulator and reset)."""
        period, due = 1.0 / self.config.env.render_fps, 0
        while self.sim.data.time >= self.next_frame_s:
            self.next_frame_s += period
            due += 1
        if due == 0:
            return
        self._aim_camera()
        if self.render_mode == "rgb_array_list":
            # Frames the ticks came too late for repeat this one, so the video keeps simulated time.
            frame = self.mujoco_renderer.render("rgb_array")
            self._frames.extend([frame] * due)
        else:
            self.mujoco_renderer.render(self.render_mode)

    def _next_disturbance(self) -> HopDisturbance:
        """Draw the coming hop's disturbances and move the floor under it (in flight, at this apex).

        The floor is the scripted height of this landing (``ground_heights_m``, 0 without one) plus the
        random ground of ``terrain_step_std_m``. A step up higher than the foot's clearance now is cut to
        1 mm below the foot: a plane floor cannot rise through the foot (a taller obstacle would be a
        wall, which this ground has not).
        """
        disturbance = NO_DISTURBANCE if self._draws is None else self._draws.hop(self._expected_hop_s)
        scripted = self._scripted_ground
        if scripted is None and self.config.disturbances.terrain_step_std_m == 0.0:
            return disturbance
        ground = disturbance.ground_height_m if self.config.disturbances.terrain_step_std_m > 0.0 else 0.0
        if scripted is not None:
            ground += scripted[min(self._hop, len(scripted) - 1)]
        self.sim.set_ground_height(min(ground, self.sim.foot_bottom_height_m() - 1e-3))
        return disturbance

    def _observe_apex(self) -> None:
        """Take the apex observation: the exact one, and the policy's (with sensing noise when on)."""
        values = self._observe()
        self._clean_observation = values.astype(np.float32)
        if self._draws is not None:
            robot = self.config.hopper
            values = self._draws.noisy_observation(values, robot.leg_rest_length_m, robot.gravity_m_per_s2)
        self._observation = values.astype(np.float32)

    def _observe(self) -> np.ndarray:
        """The exact apex observation (float64); heights from the ground the hopper stands on."""
        d, ids, robot = self.sim.data, self.sim.ids, self.config.hopper
        height = float(d.qpos[ids.qpos_z]) - self.sim.ground_height_m
        values = np.zeros(obs_layout.OBSERVATION_SIZE, dtype=np.float64)
        values[obs_layout.FORWARD_SPEED] = d.qvel[ids.dof_x]
        values[obs_layout.APEX_HEIGHT] = height
        values[obs_layout.TARGET_SPEED] = self._profile.target_speed(self._hop)
        values[obs_layout.LAST_STANCE_TIME] = self._last.stance_time
        values[obs_layout.LAST_TOUCHDOWN_ANGLE] = self._last.touchdown_angle
        values[obs_layout.LAST_LIFTOFF_ANGLE] = self._last.liftoff_angle
        values[obs_layout.BODY_PITCH] = d.qpos[ids.qpos_pitch]
        values[obs_layout.BODY_PITCH_RATE] = d.qvel[ids.dof_pitch]
        values[obs_layout.NEXT_TOUCHDOWN_VERTICAL_SPEED] = obs_layout.touchdown_vertical_speed(
            height, self._last.touchdown_angle, robot.leg_rest_length_m, robot.gravity_m_per_s2
        )
        values[obs_layout.LAST_TOUCHDOWN_VERTICAL_SPEED] = self._last.touchdown_vertical_speed
        return values

    def _reward_terms(self, hop: HopMeasurement, target: float) -> dict[str, float]:
        cfg = self.config.env
        if hop.termination is not None:
            return {
                "reward_speed": 0.0,
                "reward_sweep": 0.0,
                "reward_height": 0.0,
                "reward_alive": 0.0,
                "reward_termination": -cfg.termination_penalty,
                "reward_energy": 0.0,
            }
        speed_error = (hop.forward_speed - target) / cfg.reward_speed_scale_m_per_s
        sweep = hop.touchdown_angle + hop.liftoff_angle
        height_error = (hop.apex_height - cfg.apex_height_target_m) / cfg.reward_height_scale_m
        return {
            "reward_speed": cfg.reward_speed_weight * math.exp(-(speed_error**2)),
            "reward_sweep": cfg.reward_sweep_weight
            * min(max(sweep / (2.0 * theta_max_schedule(target, self.config.strategy)), 0.0), 1.0),
            "reward_height": cfg.reward_height_weight * math.exp(-(height_error**2)),
            "reward_alive": cfg.reward_alive_weight,
            "reward_termination": 0.0,
            "reward_energy": self._energy_cost(hop),
        }

    def _energy_cost(self, hop: HopMeasurement) -> float:
        """``reward_energy`` of a hop that did not end the episode (Rewards); 0.0 when the weight is 0."""
        weight = self.config.env.energy_cost_weight
        if weight == 0.0:
            return 0.0
        work_scale_j = self.sim.weight_n * self.config.hopper.leg_rest_length_m
        return -weight * (hop.leg_positive_work_j + hop.hip_positive_work_j) / work_scale_j

    def _info(
        self,
        hop: HopMeasurement,
        hop_index: int,
        target: float,
        stiffness: float,
        touchdown_angle: float,
        action_clipped: bool,
        rewards: dict[str, float],
    ) -> dict[str, Any]:
        d, ids = self.sim.data, self.sim.ids
        return {
            **hop.as_info(),
            "hop": hop_index,
            "time": float(d.time),
            "sweep_angle": hop.touchdown_angle + hop.liftoff_angle,
            "asymmetry": hop.liftoff_angle - hop.touchdown_angle,
            "target_speed": target,
            "stiffness": stiffness,
            "commanded_touchdown_angle": touchdown_angle,
            "action_clipped": action_clipped,
            **rewards,
            "x_position": float(d.qpos[ids.qpos_x]),
            "body_pitch": float(d.qpos[ids.qpos_pitch]),
        }


def _check_info(info: dict[str, Any]) -> None:
    """Raise RuntimeError unless ``info`` has exactly the declared keys (:data:`INFO_NAMES`): an entry
    added in one place only would otherwise go undocumented, or missing, in silence."""
    if len(info) != len(INFO_NAMES) or set(info) != set(INFO_NAMES):
        missing, undeclared = sorted(set(INFO_NAMES) - set(info)), sorted(set(info) - set(INFO_NAMES))
        raise RuntimeError(f"SlipHopperEnv info keys differ from INFO_NAMES: missing {missing}, "
                           f"undeclared {undeclared}")


def _documented(docstring: str) -> str:
    """The env docstring with its generated lists filled in; raises RuntimeError on a missing marker."""
    lists = {
        "<terminations>": hop_record.terminations_doc(),
        "<hop-measurements>": hop_record.info_doc(),
        "<env-info>": "\n".join(f"    - ``{e.name}`` ({e.unit}): {e.doc}" for e in ENV_INFO),
    }
    for marker, text in lists.items():
        if docstring.count(marker) != 1:
            raise RuntimeError(f"the SlipHopperEnv docstring must hold {marker} exactly once")
        docstring = docstring.replace(marker, text.lstrip())
    return docstring


SlipHopperEnv.__doc__ = _documented(SlipHopperEnv.__doc__ or "")
