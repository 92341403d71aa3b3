"""The station: the VFM behind the ports of the station boundary, simulated or real.

``make_station(scenario, hardware=False)`` returns the simulation station,
``make_station(scenario, hardware=True, lcm=...)`` the hardware station talking LCM to a
driver (or the software-in-the-loop process); both have the same port names.
"""

from vfm_drake.station.hardware import HardwareConfig, make_hardware_station  # noqa: F401
from vfm_drake.station.simulation import (  # noqa: F401
                                          make_contact_law,
                                          make_overhead_camera,
                                          make_simulation_station,
)
