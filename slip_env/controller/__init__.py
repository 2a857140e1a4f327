"""The in-hop low-level controller: the paper's three-part controller, run inside one env step.

One env step is one hop, apex to apex; the policy sets the leg stiffness and the touchdown angle at
the apex and the controller does the rest, every ``control_period_s`` and at the hop's events: the
leg placement and soft landing in flight (speed), the hip torque that holds the body level on
average over the hop (attitude), and the thrust that gives the next apex its height. Why each law
has the form it has (the stance attitude law, the energy-based thrust, the landing servo) is told in
``docs/design.md``, section "The in-hop controller: three parts".

Each law is one compiled (numba) function of ``(p, c, v, ...)``: the controller's records
(:mod:`~slip_env.controller.records`) and the ``MujocoViews`` of the model and data. The compiled hop loop
(:mod:`slip_env.hop_kernel`) calls them at every period and event; Python calls the same functions where
it needs a law outside a hop (the reset pose, the physics check). The package, a module a job:

- :mod:`~slip_env.controller.records`: the params and the state, each field declared once;
- :mod:`~slip_env.controller.numerics`: Python's ``max``, ``min`` and ``x ** 2`` in compiled code;
- :mod:`~slip_env.controller.kinematics`: the leg angle, the foot's height, the leg's force and inertia,
  the energies;
- :mod:`~slip_env.controller.actuators`: the leg's servo and force modes, the thrust switch;
- :mod:`~slip_env.controller.flight`: the floor estimate, the predicted touchdown, the swing, the soft and
  the late landing;
- :mod:`~slip_env.controller.stance`: the brake, the push, the attitude law, the traction override;
- :mod:`~slip_env.controller.apex_laws`: the pushes of ``apex_law`` ``"energy"`` and ``"predicted"``;
- :mod:`~slip_env.controller.events`: an episode's start, the apex, touchdown, maximum compression, liftoff;
- :mod:`~slip_env.controller.period`: :func:`~slip_env.controller.period.update`, the law of every control period.

The names of all of them are importable from here (``from slip_env import controller as law``).
"""

from slip_common.deprecation import moved_names
from slip_env.controller.actuators import set_leg_force, set_leg_servo, set_thrust, take_up_slack
from slip_env.controller.apex_laws import (
    LIFTOFF_SHORTFALL_GAIN,
    LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS,
    PREDICTION_STEP_S,
    PREDICTION_STEPS_MAX,
    PUSH_SOLVER_STEPS_MAX,
    PUSH_SOLVER_TOLERANCE_J,
    apex_law_energy_j,
    book_liftoff_miss,
    liftoff_energy_j,
    predicted_push_n,
    predicted_vertical_energy_j,
    push_for_now,
    target_apex_energy_j,
    thrust_for_now,
)
from slip_env.controller.events import on_apex, on_liftoff, on_max_compression, on_touchdown, reset
from slip_env.controller.flight import (
    flight_torque_n_m,
    landing_rates,
    lateness_s,
    on_footfall,
    retraction_offset_rad,
    swing_torque_n_m,
    time_to_touchdown_s,
    update_landing,
)
from slip_env.controller.kinematics import (
    LOADED_COMPRESSION_M,
    ballistic_energy_j,
    foot_height_m,
    hip_extension_rate,
    leg_angle_rad,
    leg_force_n,
    leg_inertia_kg_m2,
    leg_rate_rad_per_s,
    leg_spring_energy_j,
    mechanical_energy,
)
from slip_env.controller.numerics import py_max, py_min, squared
from slip_env.controller.period import update
from slip_env.controller.records import (
    ASCENT,
    COMPRESSION,
    CONTROLLER_PARAMS,
    CONTROLLER_STATE,
    DESCENT,
    INITIAL_STATE,
    REBOUND,
    Phase,
    controller_params,
    new_controller_state,
)
from slip_env.controller.stance import (
    attitude_torque_n_m,
    friction_torque_limit_n_m,
    stance_torque_n_m,
    traction_torque_n_m,
    update_brake,
    update_thrust,
)

__all__ = [
    "ASCENT",
    "COMPRESSION",
    "CONTROLLER_PARAMS",
    "CONTROLLER_STATE",
    "DESCENT",
    "INITIAL_STATE",
    "LIFTOFF_SHORTFALL_GAIN",
    "LIFTOFF_SHORTFALL_MAX_WEIGHT_LEGS",
    "LOADED_COMPRESSION_M",
    "PREDICTION_STEPS_MAX",
    "PREDICTION_STEP_S",
    "PUSH_SOLVER_STEPS_MAX",
    "PUSH_SOLVER_TOLERANCE_J",
    "REBOUND",
    "Phase",
    "apex_law_energy_j",
    "attitude_torque_n_m",
    "ballistic_energy_j",
    "book_liftoff_miss",
    "controller_params",
    "flight_torque_n_m",
    "foot_height_m",
    "friction_torque_limit_n_m",
    "hip_extension_rate",
    "landing_rates",
    "lateness_s",
    "leg_angle_rad",
    "leg_force_n",
    "leg_inertia_kg_m2",
    "leg_rate_rad_per_s",
    "leg_spring_energy_j",
    "liftoff_energy_j",
    "mechanical_energy",
    "new_controller_state",
    "on_apex",
    "on_footfall",
    "on_liftoff",
    "on_max_compression",
    "on_touchdown",
    "predicted_push_n",
    "predicted_vertical_energy_j",
    "push_for_now",
    "py_max",
    "py_min",
    "reset",
    "retraction_offset_rad",
    "set_leg_force",
    "set_leg_servo",
    "set_thrust",
    "squared",
    "stance_torque_n_m",
    "swing_torque_n_m",
    "take_up_slack",
    "target_apex_energy_j",
    "thrust_for_now",
    "time_to_touchdown_s",
    "traction_torque_n_m",
    "update",
    "update_brake",
    "update_landing",
    "update_thrust",
]

#: The liftoff rule moved beside the hop loop (:mod:`slip_env.liftoff`), its Python driver beside the physics
#: check (:class:`slip_env.physics_check.LiftoffDetector`): the old names warn (slip_common.deprecation).
__getattr__ = moved_names(
    __name__,
    {
        "LiftoffDetector": "slip_env.physics_check",
        "LIFTOFF_STATE": "slip_env.liftoff",
        "LIFTOFF_COMPRESSION_FRACTION": "slip_env.liftoff",
        "LIFTOFF_DEBOUNCE_S": "slip_env.liftoff",
        "liftoff_debounce_steps": "slip_env.liftoff",
        "liftoff_reset": "slip_env.liftoff",
        "liftoff_update": "slip_env.liftoff",
    },
)
