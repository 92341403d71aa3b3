"""The station: the VFM behind the ports of the station boundary, simulated or real.

``make_station(scenario)`` returns the simulation station, ``make_station(scenario,
hardware=True, lcm=...)`` the hardware station talking LCM to a driver (or to the
software-in-the-loop process); both have the same port names (Drake's
``MakeHardwareStation`` pattern), listed in docs/design.md, "Station boundary".
"""

from __future__ import annotations

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram

from vfm_drake.station.hardware import HardwareConfig, make_hardware_station
from vfm_drake.station.simulation import (
    make_contact_law,
    make_overhead_camera,
    make_simulation_station,
)

__all__ = ["HardwareConfig", "make_contact_law", "make_hardware_station",
           "make_overhead_camera", "make_simulation_station", "make_station"]


def make_station(scenario, *, hardware: bool = False, lcm: DrakeLcm | None = None,
                 hardware_config: HardwareConfig | None = None) -> Diagram:
    """The VFM station: with ``hardware=False`` (the default) the simulation station for
    ``scenario``, with ``hardware=True`` the hardware station, the LCM interface to the
    gripper's driver (or the software-in-the-loop process). Both have the ports
    ``steering_angle_command``, ``motor_command``, ``steering_angle_measured`` and
    ``camera_image`` (in simulation with ``camera.mode: rendered`` only); the simulation
    station adds the ground truth ``object_state``, which hardware does not have.

    Args:
        scenario: a validated Scenario (vfm_drake.config.load_scenario); the hardware
            station does not read it.
        hardware: which station.
        lcm: for the hardware station, the DrakeLcm to use instead of a new one on
            ``hardware_config.lcm_url`` (e.g. a memq:// instance shared with a test).
        hardware_config: for the hardware station, the LCM URL, channels and command
            period (HardwareConfig's defaults if None).
    """
    if hardware:
        return make_hardware_station(hardware_config or HardwareConfig(), lcm=lcm)
    return make_simulation_station(scenario)
