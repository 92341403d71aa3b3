"""A bench for Algorithm1Supervisor alone, with fixed inputs: the test plays the pose
filter."""

import math

from pydrake.systems.analysis import Simulator

from vfm_drake.config import ControllerParams
from vfm_drake.control.phases import Phase
from vfm_drake.control.supervisor import Algorithm1Supervisor
from vfm_drake.physics.angles import wrap_to_pi

GOAL = (0.02, 0.5, 1.0)
# r_c as "auto" gives it for the disk at 168 Hz (the bench has no object to resolve it by).
DISK_CYCLIC_RADIUS_M = 0.01141


def params(**changes) -> ControllerParams:
    """ControllerParams with ``changes`` and r_c a number (the disk's)."""
    return ControllerParams(**{"cyclic_radius_m": DISK_CYCLIC_RADIUS_M, **changes})


def xy(r, phi):
    return [r * math.cos(phi), r * math.sin(phi)]


def towards(r, phi, r_target, phi_target):
    """The direction [rad] from the COM at (r, phi) to the target (eq. 14's k2, k1)."""
    x, y = xy(r, phi)
    x_t, y_t = xy(r_target, phi_target)
    return math.atan2(y_t - y, x_t - x)


def same_direction(a, b):
    return abs(wrap_to_pi(a - b)) < 1e-9


class Bench:
    def __init__(self, params=params(), goal=GOAL):
        self.params = params
        self.system = Algorithm1Supervisor(params)
        self.simulator = Simulator(self.system)
        self.context = self.simulator.get_mutable_context()
        self.system.GetInputPort("goal").FixValue(self.context, list(goal))
        self.set(r=0.02, phi=0.0, psi=0.0)
        self.simulator.Initialize()

    def set(self, r, phi, psi, valid=1.0, psidot=0.0):
        """The pose filter's estimate: the COM at (r [m], phi [rad]), psi [rad], psidot
        [rad/s] (nan: unknown); by default a still object."""
        self.system.GetInputPort("estimate").FixValue(
            self.context, xy(r, phi) + [psi, 0.0, 0.0, psidot, valid])

    def shaft(self, angle):
        self.system.GetInputPort("steering_angle_measured").FixValue(self.context, [angle])

    def advance(self, seconds):
        self.simulator.AdvanceTo(self.context.get_time() + seconds)

    def until(self, condition, seconds=5.0):
        """Advances one period at a time until ``condition()``; fails after seconds."""
        end = self.context.get_time() + seconds
        while not condition():
            assert self.context.get_time() < end, "condition not reached"
            self.advance(self.params.period_s)

    def through_pause(self):
        """Advances through a pause (object still: 2 phase_pause_s and the aim) until the
        motor is on."""
        start = self.context.get_time()
        self.until(lambda: self.motor > 0.0)
        assert self.context.get_time() - start >= self.params.phase_pause_s - 1e-9

    def out(self, name):
        return self.system.GetOutputPort(name).Eval(self.context)

    @property
    def motor(self):
        return self.out("motor_command")[0]

    @property
    def aim(self):
        return self.out("steering_aim")[0]

    @property
    def phase(self):
        return Phase(int(self.out("phase")[0]))
