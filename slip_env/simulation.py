"""One hop of the MuJoCo hopper, apex to apex, as Python sees it: set up, run compiled, read back.

:class:`HopSimulator` owns the compiled model, its data and the controller's records. Its
:meth:`HopSimulator.run_hop` hands the hop to the compiled loop (:func:`slip_env.hop_kernel.hop_kernel`),
does what the loop asks between its calls (a video frame, a new timestep) and returns the hop's
:class:`~slip_env.hop_record.HopMeasurement`. How the loop steps and where it looks for events:
:mod:`slip_env.hop_kernel`.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from typing import Protocol

import mujoco
import numpy as np

from slip_env import controller as law
from slip_env import hop_kernel, hop_loads, liftoff, mujoco_native
from slip_env.config import ControllerConfig, EnvConfig, HopperConfig
from slip_env.hop_kernel import HOP_FRAME, HOP_SET_TIMESTEP
from slip_env.hop_record import HopMeasurement
from slip_env.hop_state import HOP_STATE, LOOP_PARAMS, HopCommand, HopWorkspace, start_hop
from slip_env.model import HopperIndices, build_model
from slip_env.mujoco_native import UNSTABLE_WARNINGS, views_of

__all__ = ["UNSTABLE_WARNINGS", "FrameClock", "HopCommand", "HopMeasurement", "HopSimulator", "SimulatorSnapshot"]

#: The model arrays the in-hop controller, :meth:`HopSimulator.set_ground_height` and the landing slabs write,
#: by ``MjModel`` attribute: a snapshot copies them, since MuJoCo's own state (``mjData``) does not hold them.
WRITTEN_MODEL_FIELDS: tuple[str, ...] = (
    "jnt_stiffness",
    "actuator_gainprm",
    "actuator_biasprm",
    "qpos_spring",
    "geom_pos",
    "geom_sameframe",
    "geom_size",  # the landing slabs' (slip_env.scenery), in a rendering env
)
#: The controller's and the hop loop's records a snapshot copies, by :class:`HopSimulator` attribute.
RECORD_FIELDS: tuple[str, ...] = (
    "controller_params",
    "controller_state",
    "loop_params",
    "hop_state",
    "liftoff_state",
    "liftoff_qpos",
    "liftoff_qvel",
)


class FrameClock(Protocol):
    """What a hop stops for: the time of its next frame, ``next_frame_s`` (MuJoCo's clock), and ``on_frame()``,
    called after the advance that reached it, which draws and moves ``next_frame_s`` on (one that leaves it
    is called after every advance)."""

    next_frame_s: float

    def on_frame(self) -> None: ...


@dataclasses.dataclass(frozen=True)
class SimulatorSnapshot:
    """Everything a :class:`HopSimulator` hop depends on, copied (see :meth:`HopSimulator.get_state`).

    ``data`` is a whole ``mjData`` (state, warnings and the derived quantities of the last step, which
    the next hop reads before it steps), ``model_fields`` the arrays of :data:`WRITTEN_MODEL_FIELDS`,
    ``timestep_s`` ``m.opt.timestep``, ``records`` the arrays of :data:`RECORD_FIELDS`.
    """

    data: mujoco.MjData
    model_fields: dict[str, np.ndarray]
    timestep_s: float
    records: dict[str, np.ndarray]
    physics_steps: int


class HopSimulator:
    """The hopper's model, data and low-level controller, stepped one hop at a time."""

    def __init__(
        self, hopper: HopperConfig, controller: ControllerConfig, env: EnvConfig, landing_marks: int = 0
    ) -> None:
        """``landing_marks`` > 0: the model also holds that many visual slabs (:mod:`slip_env.scenery`),
        for an env that renders; they never collide, so the hops are the same."""
        mujoco_native.warn_if_not_reference_build()
        self.hopper = hopper
        self.env_config = env
        self.model = build_model(hopper, landing_marks)
        self.data = mujoco.MjData(self.model)
        self.ids = HopperIndices.of(self.model)
        self.stance_timestep_s = hopper.timestep_s
        self.flight_timestep_s = hopper.flight_timestep_s
        self.steps_per_period = max(1, round(controller.control_period_s / hopper.flight_timestep_s))
        #: Plan each landing on the true floor (``ControllerConfig.ground_preview``, a privileged reference).
        self.ground_preview = bool(controller.ground_preview)
        self.period_s = self.steps_per_period * hopper.flight_timestep_s
        self.physics_steps = 0
        #: The controller's gains and robot (:data:`slip_env.controller.records.CONTROLLER_PARAMS`), one row.
        self.controller_params = law.controller_params(controller, hopper, self.ids)
        #: What the controller remembers (:data:`slip_env.controller.records.CONTROLLER_STATE`), one row.
        self.controller_state = law.new_controller_state()
        self.loop_params = self._loop_params()
        self.hop_state = np.zeros(1, HOP_STATE)
        self.liftoff_state = np.zeros(1, liftoff.LIFTOFF_STATE)
        self.liftoff_state[0]["debounce_steps"] = liftoff.liftoff_debounce_steps(float(self.model.opt.timestep))
        self.liftoff_qpos = np.zeros(self.model.nq)
        self.liftoff_qvel = np.zeros(self.model.nv)
        self._bind()

    def _bind(self) -> None:
        """The views of this process's model and data, and the compiled loop's bundle of them and the records."""
        self._views = views_of(self.model, self.data)
        #: What the compiled hop loop works on (:class:`slip_env.hop_state.HopWorkspace`).
        self.workspace = HopWorkspace(
            self.controller_params[0],
            self.loop_params[0],
            self.controller_state[0],
            self.hop_state[0],
            self.liftoff_state[0],
            self.liftoff_qpos,
            self.liftoff_qvel,
            self._views,
        )

    def _loop_params(self) -> np.ndarray:
        cfg = self.env_config
        values = {
            "stance_timestep_s": self.stance_timestep_s,
            "flight_timestep_s": self.flight_timestep_s,
            "steps_per_period": self.steps_per_period,
            "period_s": self.period_s,
            "landing_steps": max(1, round(hop_kernel.LANDING_UPDATE_S / self.stance_timestep_s)),
            "foot_geom": self.ids.foot_geom,
            "foot_radius_m": float(self.model.geom_size[self.ids.foot_geom][0]),
            "contact_sensor": self.ids.foot_contact_sensor,
            "grf_sensor": self.ids.foot_grf_sensor,
            "weight_n": self.weight_n,
            "impact_window_s": hop_loads.IMPACT_WINDOW_TIMECONSTANTS * self.hopper.contact_timeconst_s,
            "fall_height_m": cfg.fall_height_m,
            "fall_pitch_rad": cfg.fall_pitch_rad,
            "foot_slip_max_m": cfg.foot_slip_max_m,
            "apex_time_cap_s": cfg.apex_time_cap_s,
        }
        return np.array([tuple(values[name] for name in LOOP_PARAMS.names)], dtype=LOOP_PARAMS)

    @property
    def weight_n(self) -> float:
        """The whole robot's weight now, N (the model's total mass x |gravity|): the unit of
        ``peak_grf_body_weights``. Read from the model, so a training env that rescales the masses
        (``training.randomize_mass_fraction``) is measured in its own body weights."""
        return float(mujoco.mj_getTotalmass(self.model)) * abs(float(self.model.opt.gravity[2]))

    # --- state --------------------------------------------------------------------------------
    def reset_to_apex(
        self, height_m: float, forward_speed_m_per_s: float, leg_angle_rad: float, stiffness: float
    ) -> None:
        """Put the hopper at a flight apex: body at ``height_m`` moving at ``forward_speed_m_per_s``,
        level and still, leg at rest length aimed for a touchdown at absolute angle ``leg_angle_rad``.

        The leg waits ahead of that angle by the swing's retraction offset, where a hop's ascent
        leaves it (:func:`slip_env.controller.flight.retraction_offset_rad`): a first descent that had to
        swing it there as well would land late at high speed.
        """
        m, d, ids, v = self.model, self.data, self.ids, self._views
        p, c = self.controller_params[0], self.controller_state[0]
        # Python floats for the compiled laws: another argument type (an int, a numpy float32) would make
        # numba compile them anew in the middle of an episode.
        leg_angle_rad = float(leg_angle_rad)
        mujoco.mj_resetData(m, d)
        self.set_ground_height(0.0)
        m.jnt_stiffness[ids.leg_joint] = stiffness
        d.qpos[ids.qpos_z] = height_m
        d.qpos[ids.qpos_hip] = leg_angle_rad
        d.qvel[ids.dof_x] = forward_speed_m_per_s
        law.reset(p, c, v)
        c["swing_target_rad"] = leg_angle_rad
        mujoco.mj_forward(m, d)
        rate = law.landing_rates(p, v, leg_angle_rad, law.time_to_touchdown_s(p, c, v, leg_angle_rad))[0]
        d.qpos[ids.qpos_hip] = leg_angle_rad - law.retraction_offset_rad(p, rate)
        mujoco.mj_forward(m, d)

    def get_state(self) -> SimulatorSnapshot:
        """A copy of everything the next hop depends on: MuJoCo's whole ``mjData``, the model arrays the
        controller writes, the timestep and the controller's and hop loop's records.

        Why the whole ``mjData`` (``mj_copyData``) rather than ``mj_getState``: the hop loop reads the
        contact sensor and positions the last step computed before its first step, and the integration
        state alone would leave them as the last hop simulated left them.
        """
        m = self.model
        return SimulatorSnapshot(
            data=copy.copy(self.data),
            model_fields={name: np.array(getattr(m, name), copy=True) for name in WRITTEN_MODEL_FIELDS},
            timestep_s=float(m.opt.timestep),
            records={name: np.array(getattr(self, name), copy=True) for name in RECORD_FIELDS},
            physics_steps=int(self.physics_steps),
        )

    def set_state(self, snapshot: SimulatorSnapshot) -> None:
        """Restore a :meth:`get_state` snapshot in place (the compiled loop's views stay valid); the
        snapshot is not consumed and may be restored again. The caller checks it fits this model."""
        m = self.model
        mujoco.mj_copyData(self.data, m, snapshot.data)
        for name, values in snapshot.model_fields.items():
            getattr(m, name)[...] = values
        m.opt.timestep = snapshot.timestep_s
        for name, values in snapshot.records.items():
            getattr(self, name)[...] = values
        self.physics_steps = snapshot.physics_steps

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_views"], state["workspace"]  # addresses and views of this process's memory: rebuilt, not copied
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind()

    @property
    def ground_height_m(self) -> float:
        """Height of the floor (m): the ground the hopper lands on this hop (0 = the nominal floor)."""
        return float(self.model.geom_pos[self.ids.floor_geom, 2])

    def set_ground_height(self, height_m: float) -> None:
        """Move the floor plane to ``height_m``: MuJoCo's contact, rendering and videos all see it.

        Call it in flight (the env does so at the apex). Both the model's geom position (what
        ``mj_resetData`` copies) and the data's world position are set, and the floor is marked as not
        in its body's frame (``geom_sameframe``): MuJoCo's compiler marks a geom at its body's origin so,
        and kinematics then copies the body's pose and ignores ``geom_pos``.
        """
        floor = self.ids.floor_geom
        self.model.geom_sameframe[floor] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        self.model.geom_pos[floor, 2] = height_m
        self.data.geom_xpos[floor, 2] = height_m

    def foot_bottom_height_m(self) -> float:
        """Height (m) of the foot sphere's lowest point now."""
        return float(self.data.geom_xpos[self.ids.foot_geom, 2] - self.model.geom_size[self.ids.foot_geom, 0])

    def state_is_finite(self) -> bool:
        return bool(hop_kernel.state_is_finite(self._views))

    def has_unstable_warning(self) -> bool:
        return bool(hop_kernel.has_unstable_warning(self._views))

    # --- one hop ------------------------------------------------------------------------------
    def run_hop(self, command: HopCommand, frames: FrameClock | None = None) -> HopMeasurement:
        """Simulate from this apex to the next one as ``command`` asks (:class:`slip_env.hop_state.HopCommand`:
        the leg stiffness and touchdown angle, the apex height error the thrust law corrects, a push), stopping
        for ``frames`` (:class:`FrameClock`) whenever its next frame is due. The floor stays where
        :meth:`set_ground_height` put it; a push due after the hop's end is not applied.
        """
        m, record = self.model, self.hop_state[0]
        self.loop_params[0]["weight_n"] = self.weight_n
        if self.ground_preview:
            self.controller_state[0]["ground_estimate_m"] = self.ground_height_m
        start_hop(
            self.hop_state,
            command,
            time_s=float(self.data.time),
            timestep_s=float(m.opt.timestep),
            ground_height_m=self.ground_height_m,
            next_frame_s=math.inf if frames is None else frames.next_frame_s,
        )
        while True:
            code = hop_kernel.hop_kernel(self.workspace)
            if code == HOP_SET_TIMESTEP:
                m.opt.timestep = record["current_timestep_s"] = record["requested_timestep_s"]
            elif code == HOP_FRAME:
                frames.on_frame()
                record["next_frame_s"] = frames.next_frame_s
            else:
                break
        self.physics_steps += int(record["physics_steps"])
        return HopMeasurement.of_hop(record)
