"""What a step's ``info`` holds, declared once: the hop's measurements (:data:`slip_env.hop_record.MEASUREMENTS`)
and the env's own entries (:data:`ENV_INFO`); the assembly of a step's ``info`` and the env docstring's
generated lists follow from them."""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from slip_env import hop_record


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
#: Every ``info`` key of a step, in order: the hop's measurements, then :data:`ENV_INFO`.
INFO_NAMES: tuple[str, ...] = (*hop_record.MEASUREMENT_NAMES, *(e.name for e in ENV_INFO))
#: The names ``info["termination"]`` takes (declared in :data:`slip_env.hop_record.TERMINATIONS`).
TERMINATIONS = tuple(t.name for t in hop_record.TERMINATIONS)


def step_info(hop: Any, sim: Any, rewards: dict[str, float], /, **entries: Any) -> dict[str, Any]:
    """A step's ``info``: the measurements of ``hop`` (a :class:`~slip_env.hop_record.HopMeasurement`), the
    sweep and asymmetry it made, the clock, body and floor of the hop simulator ``sim`` at its end, the reward
    terms and the env's other :data:`ENV_INFO` ``entries`` by name, in :data:`INFO_NAMES` order. The body's
    place is NaN after an ``"unstable"`` hop (its state is no apex).

    Raises:
        RuntimeError: unless that is exactly the declared keys (:func:`check_info`).
    """
    d, ids = sim.data, sim.ids
    values = {
        "time": float(d.time),
        "sweep_angle": hop.touchdown_angle + hop.liftoff_angle,
        "asymmetry": hop.liftoff_angle - hop.touchdown_angle,
        **rewards,
        "x_position": float(d.qpos[ids.qpos_x]),
        "body_pitch": float(d.qpos[ids.qpos_pitch]),
        "ground_height_m": sim.ground_height_m,
        **entries,
    }
    if hop.termination == "unstable":
        values["x_position"] = values["body_pitch"] = math.nan
    measured = hop.as_info()
    check_info({**measured, **values})
    return {**measured, **{e.name: values[e.name] for e in ENV_INFO}}


def check_info(info: dict[str, Any]) -> None:
    """Raise RuntimeError unless ``info`` has exactly the declared keys (:data:`INFO_NAMES`): an entry
    added in one place only would otherwise go undocumented, or missing, in silence."""
    if len(info) != len(INFO_NAMES) or set(info) != set(INFO_NAMES):
        missing, undeclared = sorted(set(INFO_NAMES) - set(info)), sorted(set(info) - set(INFO_NAMES))
        raise RuntimeError(f"SlipHopperEnv info keys differ from INFO_NAMES: missing {missing}, "
                           f"undeclared {undeclared}")


def documented(docstring: str) -> str:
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
