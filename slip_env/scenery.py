"""The ground each landing met, drawn for videos: a visual slab at every footfall's floor height.

The floor MuJoCo collides with is one plane moved under each landing
(``slip_env.simulation.HopSimulator.set_ground_height``), so a picture of it shows flat ground
whatever the terrain. When the env renders, its model gets :data:`LANDING_MARKS` visual-only boxes
(``contype=conaffinity=0``: the contact stays the plane's alone) and the plane goes to a geom group
MuJoCo does not draw; :class:`LandingMarks` lays the boxes between hops as contiguous terraces, one per
landing at that landing's floor height, with the nominal floor (0 m) ahead of the coming landing.
Without rendering the model is the plain one, so hops run exactly as before.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

#: Slabs in the ring: older landings reuse the oldest slab (a dozen hops back is out of the frame).
LANDING_MARKS = 12
#: Every slab's bottom (m): below any floor the env makes (scripted +-0.3 m plus the random ground).
SLAB_BOTTOM_M = -0.8
#: Half the slabs' depth across the plane of motion (m): the front face, 0.5 m before the foot, shows
#: the ground's profile to the side camera.
SLAB_HALF_DEPTH_M = 0.5
#: A geom group MuJoCo's default visual options do not draw: the moving physics floor goes there.
HIDDEN_GROUP = 3
#: Where an unused slab waits (m, z): out of every view.
PARKED_Z_M = -50.0
#: Two plain earth colours, alternating by landing so each landing's slab is told from the next.
SLAB_RGBA = ("0.62 0.50 0.36 1", "0.50 0.40 0.29 1")
#: The nominal floor ahead of the coming landing, a neutral grey: not yet the ground of any landing.
AHEAD_RGBA = "0.55 0.55 0.52 1"
#: The plain far ground behind the slabs' band.
BACKDROP_RGBA = "0.42 0.47 0.40 1"
#: A slab reaches at least this far past its footfall (m), so a hop in place still shows its slab.
MIN_HALF_WIDTH_M = 0.15
#: Half the length of the start's slab and of the ground ahead (m): wider than any view.
FAR_M = 30.0


def scenery_xml(count: int = LANDING_MARKS) -> str:
    """MJCF worldbody geoms of the ring of ``count`` slabs, the ground ahead and the backdrop, all visual."""
    if count < 2:
        raise ValueError(f"count (landing slabs) must be >= 2, got {count}")
    visual = 'contype="0" conaffinity="0" density="0"'
    size = f"0.1 {SLAB_HALF_DEPTH_M!r} 0.1"
    geoms = [
        f'<geom name="landing_{i}" type="box" size="{size}" pos="0 0 {PARKED_Z_M!r}" '
        f'rgba="{SLAB_RGBA[i % 2]}" {visual}/>'
        for i in range(count)
    ]
    geoms.append(f'<geom name="ground_ahead" type="box" size="{size}" pos="0 0 {PARKED_Z_M!r}" '
                 f'rgba="{AHEAD_RGBA}" {visual}/>')
    geoms.append(f'<geom name="ground_backdrop" type="plane" size="0 0 0.1" pos="0 0 {SLAB_BOTTOM_M!r}" '
                 f'rgba="{BACKDROP_RGBA}" {visual}/>')
    return "\n    ".join(geoms)


@dataclasses.dataclass
class LandingMarks:
    """The ring of slabs of a rendering model and where the last landings were.

    Slab ``landing`` is the newest landing's, at footfall ``landing_x_m``; the one before it (footfall
    ``before_x_m``) ends half-way between the two footfalls, where this one begins. ``touched``: the
    newest slab sits under the measured footfall (until then under the predicted one); ``landings``:
    the landings laid since the reset (0: only the start's slab).
    """

    slabs: tuple[int, ...]
    ahead: int
    left_m: np.ndarray
    right_m: np.ndarray
    top_m: np.ndarray
    landing: int = 0
    landing_x_m: float = 0.0
    before_x_m: float = 0.0
    touched: bool = True
    landings: int = 0

    @classmethod
    def of(cls, model: mujoco.MjModel) -> LandingMarks | None:
        """The slabs of ``model`` (built with :func:`scenery_xml`), or None for a model without them."""
        ids = []
        while (index := mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"landing_{len(ids)}")) >= 0:
            ids.append(index)
        if not ids:
            return None
        ahead = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground_ahead")
        for geom in (*ids, ahead):
            # Placed by geom_pos from here on: the compiler may mark a geom as its body's frame, and
            # kinematics would then ignore geom_pos (see HopSimulator.set_ground_height).
            model.geom_sameframe[geom] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE
        n = len(ids)
        return cls(tuple(ids), ahead, np.zeros(n), np.zeros(n), np.full(n, PARKED_Z_M))

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, x_m: float, ground_m: float) -> None:
        """Forget every landing: the start's slab under ``x_m`` at ``ground_m``, the others parked."""
        for slot in range(len(self.slabs)):
            self._park(model, data, slot)
        self.landing, self.landing_x_m, self.touched, self.landings = 0, float(x_m), True, 0
        self.top_m[0] = ground_m
        self.left_m[0] = x_m - FAR_M
        self._lay(model, data)

    def coming(self, model: mujoco.MjModel, data: mujoco.MjData, footfall_x_m: float, ground_m: float) -> None:
        """A new landing at the predicted ``footfall_x_m`` on a floor at ``ground_m`` (called at the apex)."""
        self.before_x_m = self.landing_x_m
        self.landing = (self.landing + 1) % len(self.slabs)
        self.landing_x_m, self.touched = float(footfall_x_m), False
        self.landings += 1
        self.top_m[self.landing] = ground_m
        self._lay(model, data)

    def touchdown(self, model: mujoco.MjModel, data: mujoco.MjData, foot_x_m: float) -> None:
        """Move the newest slab under the measured footfall ``foot_x_m`` (once per landing)."""
        if self.touched:
            return
        self.landing_x_m, self.touched = float(foot_x_m), True
        self._lay(model, data)

    def _lay(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        new = self.landing
        if self.landings == 0:  # the start's slab reaches out of the view both ways
            self.right_m[new] = self.landing_x_m + FAR_M
        else:  # the slab before ends half-way to this footfall, where this one begins
            before = (new - 1) % len(self.slabs)
            middle = 0.5 * (self.before_x_m + self.landing_x_m)
            self.right_m[before] = self.left_m[new] = middle
            self._write(model, data, before)
            self.right_m[new] = self.landing_x_m + max(self.landing_x_m - middle, MIN_HALF_WIDTH_M)
        self._write(model, data, new)
        self._place(model, data, self.ahead, self.right_m[new], self.right_m[new] + 2 * FAR_M, 0.0)

    def _write(self, model: mujoco.MjModel, data: mujoco.MjData, slot: int) -> None:
        self._place(model, data, self.slabs[slot], self.left_m[slot], self.right_m[slot], self.top_m[slot])

    def _park(self, model: mujoco.MjModel, data: mujoco.MjData, slot: int) -> None:
        self.top_m[slot] = PARKED_Z_M
        geom = self.slabs[slot]
        model.geom_pos[geom] = data.geom_xpos[geom] = (0.0, 0.0, PARKED_Z_M)

    @staticmethod
    def _place(
        model: mujoco.MjModel, data: mujoco.MjData, geom: int, left_m: float, right_m: float, top_m: float
    ) -> None:
        # Both the model's position (what the next physics step's kinematics copies) and the data's
        # (what a frame rendered before that step shows).
        half_height = max(0.5 * (top_m - SLAB_BOTTOM_M), 1e-3)
        model.geom_size[geom] = (max(0.5 * (right_m - left_m), 1e-3), SLAB_HALF_DEPTH_M, half_height)
        model.geom_pos[geom] = data.geom_xpos[geom] = (0.5 * (left_m + right_m), 0.0, SLAB_BOTTOM_M + half_height)


def predicted_footfall_x_m(
    x_m: float, z_m: float, vx_m_per_s: float, ground_m: float, leg_m: float, angle_rad: float, g_m_per_s2: float
) -> float:
    """Where a leg of length ``leg_m`` held at ``angle_rad`` (forward of vertical) touches a floor at
    ``ground_m``, falling ballistically from an apex at (``x_m``, ``z_m``) moving at ``vx_m_per_s``: where
    the slab of a coming landing is laid before the touchdown is measured."""
    drop = max(z_m - ground_m - leg_m * math.cos(angle_rad), 0.0)
    return x_m + vx_m_per_s * math.sqrt(2.0 * drop / g_m_per_s2) + leg_m * math.sin(angle_rad)
