"""Section ``hopper`` of ``configs/hopper.yaml``: the physical hopper, :class:`HopperConfig`."""

from __future__ import annotations

import math

from slip_common.config import Bounds, check_range, require
from slip_model.params import Real, Text, parameters

#: MuJoCo's integrators (``integrator``).
INTEGRATORS = ("Euler", "implicitfast", "implicit", "RK4")
#: MuJoCo's friction cones (``friction_cone``).
FRICTION_CONES = ("elliptic", "pyramidal")

# Why bounds: every env keyword must fail by name on a nonsense value (a 1 ns timestep never finishes a hop,
# a 1 ug body only gives a MuJoCo compiler message), not inside MuJoCo.
#: The physical range of each numeric :class:`HopperConfig` key, ``(low, high, low_is_open)``
#: (:data:`slip_common.config.Bounds`); units are those of the key's name.
HOPPER_BOUNDS: Bounds = {
    "mass_kg": (1.0, 500.0, False),
    "body_pitch_inertia_kg_m2": (1e-3, 1e3, False),
    "body_to_leg_mass_ratio": (1.0, 1e3, False),
    "leg_rest_length_m": (0.1, 3.0, False),
    "thigh_length_m": (0.05, 3.0, False),  # a rod under 2.5 cm has inertias MuJoCo's compiler rejects
    "foot_radius_m": (1e-3, 0.1, False),
    "gravity_m_per_s2": (0.1, 100.0, False),
    "friction_coefficient": (0.01, 10.0, False),
    "leg_damping_n_s_per_m": (0.0, 1e4, False),
    "hip_damping_n_m_s_per_deg": (0.0, 10.0, False),
    "leg_compression_max_m": (1e-3, 3.0, False),
    "leg_extension_max_m": (1e-3, 1.0, False),
    "timestep_s": (2e-5, 1e-3, False),  # <= 2.5e5 MuJoCo steps per hop at the longest apex_time_cap_s
    "flight_timestep_s": (2e-5, 2e-3, False),
    "contact_timeconst_s": (4e-5, 0.1, False),
    "contact_dampratio": (0.01, 10.0, False),
    "contact_impedance_min": (0.0001, 0.95, False),
    "contact_impedance_width_m": (1e-6, 0.01, False),
    "friction_impratio": (0.1, 100.0, False),
}


@parameters
class HopperConfig:
    """The planar one-legged hopper of the paper's co-simulation (spec section 5).

    A body (``mass_kg``, pitch inertia) slides in x and z and pitches; a thigh hangs on a hip hinge
    at the body's centre of mass, so leg forces through the hip exert no pitch torque; a shank
    slides on a prismatic joint along the thigh, its spring being MuJoCo's joint spring (stiffness
    written per hop, ``springref`` at rest length). The leg mass ``mass_kg / body_to_leg_mass_ratio``
    is split evenly between thigh and shank. ``leg_rest_length_m`` is hip to foot contact point.

    MuJoCo has one sliding friction coefficient; ``friction_coefficient`` defaults to the paper's
    *dynamic* 0.75 (not the static 0.8): the foot of a soft-contact simulator always creeps a little,
    so the kinetic value is the one that bounds the force ratio it can sustain, and the lower value
    is the conservative one (tan 30 deg = 0.58 still fits inside it).

    Numerics (checked by ``tests/test_env_physics.py`` against the exact SLIP stance over 1-15 m/s and
    10-35 deg): semi-implicit Euler at ``timestep_s`` = 50 us in stance and near every event, at
    ``flight_timestep_s`` = 0.5 ms far from them; contacts at MuJoCo's stiffest time constant for the
    stance step (2 x 50 us), a little overdamped (1.5), with an impedance (MuJoCo's solimp) of
    ``contact_impedance_min`` = 0.5 over the first ``contact_impedance_width_m`` = 60 um of penetration
    rising to 0.95 beyond: a lightly loaded foot (just after touchdown, just before liftoff) then
    settles a few microns into the floor instead of losing it for single steps, while a loaded one
    meets the stiff contact; the elliptic friction cone (a pyramidal one couples normal and friction forces at its
    edges and chatters more); a 3 mm foot, whose rolling moves the SLIP pivot by at most a few
    millimetres per stance; ``friction_impratio`` 10 makes the friction constraint ten times harder
    than the normal one, so the foot does not creep under high tangential force.
    """

    mass_kg: Real = 30.0
    """The body's mass (kg), the leg's not included."""
    body_pitch_inertia_kg_m2: Real = 2.5
    """The body's pitch inertia about its centre of mass (kg m^2)."""
    body_to_leg_mass_ratio: Real = 20.0
    """Body mass : leg mass; the leg's mass is split evenly between thigh and shank."""
    leg_rest_length_m: Real = 0.6
    """Hip to the foot's contact point, the spring at rest (m)."""
    thigh_length_m: Real = 0.3
    """Hip to the prismatic joint (m); the shank is the rest of the leg."""
    foot_radius_m: Real = 0.003
    """The foot sphere's radius (m): its rolling moves the SLIP pivot by radius x sweep."""
    gravity_m_per_s2: Real = 9.81
    """Gravity's magnitude (m/s^2)."""
    friction_coefficient: Real = 0.75
    """The foot-floor sliding friction (MuJoCo has one coefficient: the paper's dynamic one)."""
    leg_damping_n_s_per_m: Real = 10.0
    """Viscous damping of the prismatic joint (N s/m)."""
    hip_damping_n_m_s_per_deg: Real = 1e-6
    """Viscous damping of the hip (N m s/deg, the paper's unit; in SI: ``hip_damping_n_m_s_per_rad``)."""
    leg_compression_max_m: Real = 0.25
    """The prismatic joint's hard stop in compression (m)."""
    leg_extension_max_m: Real = 0.05
    """The prismatic joint's range beyond rest length (m): how far the flight servo may extend the leg."""
    timestep_s: Real = 5e-5
    """The physics step in stance and near every event (s)."""
    flight_timestep_s: Real = 5e-4
    """The physics step in flight far from any event (s)."""
    integrator: Text = "Euler"
    """MuJoCo's integrator (one of :data:`~slip_env.config.hopper.INTEGRATORS`)."""
    contact_timeconst_s: Real = 1e-4
    """The contact's time constant (MuJoCo's solref; at least 2 x ``timestep_s``) (s)."""
    contact_dampratio: Real = 1.5
    """The contact's damping ratio (MuJoCo's solref)."""
    contact_impedance_min: Real = 0.5
    """The contact's impedance at no penetration (MuJoCo's solimp), rising to 0.95 ..."""
    contact_impedance_width_m: Real = 6e-5
    """... over this penetration (m): a light load keeps its contact, a loaded foot meets the stiff one."""
    friction_impratio: Real = 10.0
    """How much harder the friction constraint is than the normal one (MuJoCo's impratio): no creep."""
    friction_cone: Text = "elliptic"
    """MuJoCo's friction cone (one of :data:`~slip_env.config.hopper.FRICTION_CONES`)."""

    def __post_init__(self) -> None:
        check_range(self, HOPPER_BOUNDS)
        for name in (
            "friction_impratio",
            "mass_kg",
            "body_pitch_inertia_kg_m2",
            "body_to_leg_mass_ratio",
            "leg_rest_length_m",
            "thigh_length_m",
            "foot_radius_m",
            "gravity_m_per_s2",
            "friction_coefficient",
            "leg_compression_max_m",
            "leg_extension_max_m",
            "timestep_s",
            "flight_timestep_s",
            "contact_timeconst_s",
            "contact_dampratio",
        ):
            require(getattr(self, name) > 0, f"{name} must be > 0, got {getattr(self, name)}")
        for name in ("leg_damping_n_s_per_m", "hip_damping_n_m_s_per_deg"):
            require(getattr(self, name) >= 0, f"{name} must be >= 0, got {getattr(self, name)}")
        require(
            self.foot_radius_m < self.thigh_length_m < self.leg_rest_length_m - self.foot_radius_m,
            "need foot_radius_m < thigh_length_m < leg_rest_length_m - foot_radius_m",
        )
        require(
            self.leg_rest_length_m - self.thigh_length_m >= 0.05,
            "the shank (leg_rest_length_m - thigh_length_m) must be >= 0.05 m",
        )
        require(
            self.leg_compression_max_m < self.leg_rest_length_m - self.thigh_length_m,
            "leg_compression_max_m must be shorter than the shank (leg_rest_length_m - thigh_length_m)",
        )
        require(
            self.flight_timestep_s >= self.timestep_s,
            "flight_timestep_s must be >= timestep_s (the stance step)",
        )
        require(self.integrator in INTEGRATORS, f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}")
        require(
            self.friction_cone in FRICTION_CONES,
            f"friction_cone must be one of {FRICTION_CONES}, got {self.friction_cone!r}",
        )
        require(
            self.contact_timeconst_s >= 2 * self.timestep_s,
            "contact_timeconst_s must be >= 2 * timestep_s (MuJoCo's stability rule for soft contacts)",
        )

    @property
    def leg_mass_kg(self) -> float:
        """Thigh plus shank mass, kg."""
        return self.mass_kg / self.body_to_leg_mass_ratio

    @property
    def segment_mass_kg(self) -> float:
        """Mass of the thigh and of the shank (each half the leg), kg."""
        return 0.5 * self.leg_mass_kg

    @property
    def hip_damping_n_m_s_per_rad(self) -> float:
        """The hip damping in SI: N m s/deg * (180/pi) deg/rad."""
        return self.hip_damping_n_m_s_per_deg * 180.0 / math.pi

    @property
    def sprung_mass_kg(self) -> float:
        """Body plus thigh, kg: what the leg spring carries in stance (the shank stops at touchdown).

        The SLIP point mass an analytic policy plans for (:attr:`slip_env.hopper.SlipHopperEnv.robot`).
        """
        return self.mass_kg + self.segment_mass_kg
