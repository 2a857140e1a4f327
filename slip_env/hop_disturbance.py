"""The world under the coming hop: its disturbances drawn and the floor moved under its landing, at the apex."""

from __future__ import annotations

from typing import Any

from slip_env.disturbances import NO_DISTURBANCE, DisturbanceConfig, HopDisturbance

#: A step up is cut to this far (m) below the foot: a plane floor cannot rise through the foot (a taller
#: obstacle would be a wall, which this ground has not).
FLOOR_BELOW_FOOT_M = 1e-3


def next_hop_disturbance(sim: Any, episode: Any, config: DisturbanceConfig) -> HopDisturbance:
    """Draw the coming hop's disturbances (from ``episode.draws``, an
    :class:`~slip_env.episode.EpisodeState`'s) and move the floor of the hop simulator ``sim`` under its landing.

    The floor is the scripted height of this landing (``ground_heights_m``, 0 without one) plus the random ground
    of ``terrain_step_std_m``, at most :data:`FLOOR_BELOW_FOOT_M` below the foot's clearance now.
    """
    disturbance = NO_DISTURBANCE if episode.draws is None else episode.draws.hop(episode.expected_hop_s)
    scripted = episode.scripted_ground
    if scripted is None and config.terrain_step_std_m == 0.0:
        return disturbance
    ground = disturbance.ground_height_m if config.terrain_step_std_m > 0.0 else 0.0
    if scripted is not None:
        ground += scripted[min(episode.hop, len(scripted) - 1)]
    sim.set_ground_height(min(ground, sim.foot_bottom_height_m() - FLOOR_BELOW_FOOT_M))
    return disturbance
