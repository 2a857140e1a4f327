"""What a rendering ``SlipHopper-v0`` draws, and when: the ``side_track`` camera, the ground's force on the foot,
each landing's floor slab (:mod:`slip_env.scenery`) and one frame clock of ``1 / render_fps`` simulated seconds.

The clock runs on across hops: the hop loop stops when its next frame is due (:class:`HopRenderer` is the
hop simulator's :class:`~slip_env.simulation.FrameClock`), so an episode of ``S`` simulated seconds gets
``1 + floor(S * render_fps)`` frames (to within one physics step) whatever the hop durations. Rendering never
changes the simulation.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import mujoco
import numpy as np
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

from slip_env.display import IN_HOP_RENDER_MODES
from slip_env.scenery import LandingMarks, predicted_footfall_x_m

#: Height (m, world frame) of the ``side_track`` camera in every mode: about the middle of the view from
#: the floor to a 0.7 m apex, a fixed height so the floor stays still in the frame.
CAMERA_HEIGHT_M = 0.6
#: Length (m) of the drawn ground force per body weight: a stance's 2-3 body weights reach up to the torso.
CONTACT_FORCE_M_PER_BODY_WEIGHT = 0.2
#: Width of the drawn force, of the model's mean size: about the shank's width, so both show.
CONTACT_FORCE_WIDTH = 0.06
#: Colour of the drawn force (RGBA): red on the brown ground and the grey leg.
CONTACT_FORCE_RGBA = (0.95, 0.2, 0.15, 0.9)


class HopRenderer:
    """The renderer of one env (``render_mode`` one of :data:`slip_env.display.RENDER_MODES` or None), its
    frame clock and its landing slabs; ``config`` an :class:`~slip_env.config.EnvConfig`, ``sim`` the env's
    :class:`~slip_env.simulation.HopSimulator`."""

    def __init__(self, sim: Any, render_mode: str | None, config: Any) -> None:
        self.sim = sim
        self.render_mode = render_mode
        self.config = config
        #: The landing slabs of a rendering model (None for a model without them).
        self.marks = LandingMarks.of(sim.model)
        #: The frames recorded since the last :meth:`render` (``rgb_array_list``).
        self.frames: list[np.ndarray] = []
        #: The frame clock: the next frame's time (MuJoCo's clock; inf = none due).
        self.next_frame_s = math.inf
        self.mujoco_renderer = self._make_renderer()

    @property
    def in_hop(self) -> bool:
        """Whether this mode draws during a hop (:data:`~slip_env.display.IN_HOP_RENDER_MODES`)."""
        return self.render_mode in IN_HOP_RENDER_MODES

    def reset(self) -> None:
        """A new episode at the sim's apex: the start's slab under it, no frames, the apex the first frame."""
        sim = self.sim
        if self.marks is not None:
            self.marks.reset(sim.model, sim.data, float(sim.data.qpos[sim.ids.qpos_x]), sim.ground_height_m)
        self.frames = []
        if self.in_hop:
            self.next_frame_s = float(sim.data.time)
            self.on_frame()

    def before_hop(self, touchdown_angle_rad: float) -> HopRenderer | None:
        """At the apex, with the floor moved under the coming landing: lay its slab under the ballistic footfall
        of the commanded aim (:func:`slip_env.scenery.predicted_footfall_x_m`; the first frame in contact moves it
        under the foot). Returns the frame clock the hop stops for (None where no frame is drawn in a hop)."""
        if self.marks is not None:
            sim, ids = self.sim, self.sim.ids
            d, robot = sim.data, sim.hopper
            x = predicted_footfall_x_m(
                float(d.qpos[ids.qpos_x]), float(d.qpos[ids.qpos_z]), float(d.qvel[ids.dof_x]), sim.ground_height_m,
                robot.leg_rest_length_m, touchdown_angle_rad, robot.gravity_m_per_s2,
            )
            self.marks.coming(sim.model, d, x, sim.ground_height_m)
        return self if self.in_hop else None

    def on_frame(self) -> None:
        """Draw the frames the clock has come to and move it on (the hop simulator calls it when one is due)."""
        period, due = 1.0 / self.config.render_fps, 0
        while self.sim.data.time >= self.next_frame_s:
            self.next_frame_s += period
            due += 1
        if due == 0:
            return
        self._aim_camera()
        if self.render_mode == "rgb_array_list":
            # Frames the clock came too late for repeat this one, so the video keeps simulated time.
            frame = self.mujoco_renderer.render("rgb_array")
            self.frames.extend([frame] * due)
        else:
            self.mujoco_renderer.render(self.render_mode)

    def render(self) -> np.ndarray | list[np.ndarray] | None:
        """``rgb_array``: the present frame; ``rgb_array_list``: the frames since the last call (then
        forgotten); ``human``: refresh the window (None)."""
        if self.render_mode == "rgb_array_list":
            frames, self.frames = self.frames, []
            return frames
        self._aim_camera()
        return self.mujoco_renderer.render(self.render_mode)

    def close(self) -> None:
        if self.mujoco_renderer is not None:
            self.mujoco_renderer.close()

    def get_state(self) -> tuple[float, LandingMarks | None]:
        """A copy of the frame clock and the slabs' places (what a snapshot keeps; the frames are not rewound)."""
        return self.next_frame_s, copy.deepcopy(self.marks)

    def set_state(self, state: tuple[float, LandingMarks | None]) -> None:
        self.next_frame_s, marks = state
        self.marks = copy.deepcopy(marks)

    # --- pickling: the renderer holds an OpenGL context; rebuild it instead -----------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["mujoco_renderer"] = None
        state["frames"] = []
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.mujoco_renderer = self._make_renderer()

    def _make_renderer(self) -> MujocoRenderer:
        """The renderer of the ``side_track`` camera, drawing the ground's force on the foot as an arrow
        (MuJoCo's contact-force flag; :data:`CONTACT_FORCE_M_PER_BODY_WEIGHT` long per body weight)."""
        m = self.sim.model
        if self.render_mode is not None:
            # MuJoCo draws a force F as F * vis.map.force / stat.meanmass metres; a visual setting only.
            m.vis.map.force = CONTACT_FORCE_M_PER_BODY_WEIGHT * float(m.stat.meanmass) / self.sim.weight_n
            m.vis.scale.forcewidth = CONTACT_FORCE_WIDTH
            m.vis.rgba.contactforce = CONTACT_FORCE_RGBA
        return MujocoRenderer(
            m, self.sim.data, None, self.config.render_width, self.config.render_height, camera_name="side_track",
            visual_options={mujoco.mjtVisFlag.mjVIS_CONTACTFORCE: True},
        )

    def _aim_camera(self) -> None:
        """Put the ``side_track`` camera beside the torso at :data:`CAMERA_HEIGHT_M`, before a frame.

        Why: the model's camera tracks the centre of mass in height too, which holds the body still and
        makes the ground bob; a fixed height shows the hop. Only the camera's world position (a derived
        quantity the next physics step recomputes, read by nothing but the renderer) is written.
        """
        d, ids = self.sim.data, self.sim.ids
        d.cam_xpos[ids.camera, 0] = d.xpos[ids.torso_body, 0]
        d.cam_xpos[ids.camera, 2] = CAMERA_HEIGHT_M
        if self.marks is not None and not self.marks.touched and d.sensordata[ids.foot_contact_sensor] > 0:
            self.marks.touchdown(self.sim.model, d, float(d.geom_xpos[ids.foot_geom, 0]))
