"""The hardware station's ports over memq://, and the LCM types' generation."""

import filecmp
import os
import subprocess
import sys

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource
from pydrake.systems.sensors import ImageRgba8U

from vfm_drake.hardware.camera_publisher import add_camera_image_publisher
from vfm_drake.lcmtypes import lcmt_vfm_command, lcmt_vfm_status
from vfm_drake.station.hardware import HardwareConfig, make_hardware_station

LCMTYPES = os.path.join(os.path.dirname(__file__), os.pardir, "vfm_drake", "lcmtypes")


def test_generated_lcm_types_match_lcm_gen(tmp_path):
    lcm_gen = os.path.join(os.path.dirname(sys.executable), "lcm-gen")
    sources = sorted(os.path.join(LCMTYPES, f) for f in os.listdir(LCMTYPES)
                     if f.endswith(".lcm"))
    subprocess.run([lcm_gen, "-p", "--ppath", str(tmp_path)] + sources, check=True,
                   capture_output=True)
    generated = tmp_path / "vfm_lcmtypes"
    names = sorted(os.listdir(generated))
    assert names == ["__init__.py", "lcmt_vfm_command.py", "lcmt_vfm_pose.py",
                     "lcmt_vfm_probe_segment.py", "lcmt_vfm_status.py"]
    match, mismatch, errors = filecmp.cmpfiles(
        generated, LCMTYPES, names, shallow=False)
    assert (mismatch, errors) == ([], [])


def test_memq_round_trip_through_the_station_ports():
    lcm = DrakeLcm("memq://")
    commands = []
    lcm.Subscribe("VFM_COMMAND", lambda data: commands.append(lcmt_vfm_command.decode(data)))
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_hardware_station(HardwareConfig(),
                                                                      lcm=lcm))
    steer = builder.AddSystem(ConstantVectorSource([0.75]))
    motor = builder.AddSystem(ConstantVectorSource([240.0, 0.5, 0.1]))
    builder.Connect(steer.get_output_port(), station.GetInputPort("steering_angle_command"))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    # A camera publishing on the same LCM, as the SIL and `vfm-drake camera` do.
    rgba = np.zeros((48, 64, 4), np.uint8)
    rgba[..., 0] = np.arange(64, dtype=np.uint8)[None, :]
    rgba[..., 3] = 255
    image = ImageRgba8U(64, 48)
    image.mutable_data[:] = rgba
    image_source = builder.AddSystem(ConstantValueSource(AbstractValue.Make(image)))
    add_camera_image_publisher(builder, image_source.get_output_port(), lcm=lcm,
                               frame_rate_hz=60.0)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.05)
    assert commands and commands[-1].steering_angle_rad == 0.75
    assert (commands[-1].motor_frequency_hz, commands[-1].duty_cycle,
            commands[-1].pulse_period_s) == (240.0, 0.5, 0.1)
    status = lcmt_vfm_status()
    status.steering_angle_measured_rad = 0.7432
    status.homed = status.running = True
    lcm.Publish("VFM_STATUS", status.encode())
    simulator.AdvanceTo(0.1)
    context = station.GetMyContextFromRoot(simulator.get_context())
    assert station.GetOutputPort("steering_angle_measured").Eval(context)[0] == 0.7432
    assert station.GetOutputPort("vfm_status").Eval(context).running
    received = station.GetOutputPort("camera_image").Eval(context)
    assert (received.width(), received.height()) == (64, 48)
    np.testing.assert_array_equal(received.data, rgba)
