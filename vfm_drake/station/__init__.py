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
    """The station for a validated ``scenario``: simulated, or with ``hardware`` the one
    that talks to the gripper over LCM (``hardware_config``'s URL and channels, through
    ``lcm`` if given). The hardware station has no ``object_state``: there is no ground
    truth on hardware."""
    if hardware:
        return make_hardware_station(hardware_config or HardwareConfig(), lcm=lcm)
    return make_simulation_station(scenario)
