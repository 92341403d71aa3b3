"""make_simulation_station: the simulated VFM behind the station's ports (docs/design.md,
"Station boundary").

Ports of the returned Diagram (the same names as the hardware station's):

- input ``steering_angle_command`` (1): absolute shaft direction alpha in O [rad].
- input ``motor_command`` (3): frequency_hz [Hz] (0 = off), duty_cycle in [0, 1],
  pulse_period_s [s].
- output ``steering_angle_measured`` (1): encoder reading [rad].
- output ``object_state`` (6): ground truth (r, phi, psi, rdot, phidot, psidot) in O, SI
  units; for evaluation only, never for the controller.

- output ``camera_image`` (ImageRgba8U), with ``camera.mode: rendered`` only: the
  OverheadCamera's 60 Hz frames of the object and its ArUco marker, rendered only when the
  port is evaluated. With ``camera.mode: pose_noise`` the station renders nothing and the
  port is absent rather than fake; vfm_drake.estimation.add_pose_estimator
  then feeds a PoseNoiseEstimator from ``object_state``.
"""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder

from vfm_drake.config import Scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.perception.camera_model import overhead_camera_model
from vfm_drake.perception.marker import marker_geometry
from vfm_drake.physics.averaged import AveragedContactLaw, load_calibration
from vfm_drake.physics.contact import CycleContactLaw
from vfm_drake.physics.thin_object import ThinObject
from vfm_drake.plants.multibody_reference import add_multibody_grasp
from vfm_drake.plants.polar_object_plant import PolarObjectPlant
from vfm_drake.systems.averaged_contact import AveragedVibrationContact
from vfm_drake.systems.erm_force_source import ErmForceSource
from vfm_drake.systems.fused_dynamics import FusedVfmDynamics
from vfm_drake.systems.overhead_camera import OverheadCamera
from vfm_drake.systems.steering_actuator import SteeringActuator
from vfm_drake.systems.stick_slip_contact import StickSlipContact


def make_contact_law(scenario: Scenario, thin_object: ThinObject):
    """The contact law the scenario's fidelity asks for (CycleContactLaw or
    AveragedContactLaw)."""
    sim = scenario.simulation
    if sim.fidelity == "cycle":
        return CycleContactLaw(thin_object, scenario.contact, sim.cycle_time_step_s)
    return AveragedContactLaw(thin_object, scenario.contact, scenario.erm,
                              sim.averaged_time_step_s,
                              load_calibration(sim.averaged_calibration_file),
                              resistive=sim.averaged_resistance == "calibrated")


def make_overhead_camera(scenario: Scenario, thin_object: ThinObject) -> OverheadCamera:
    """The scenario's OverheadCamera looking at ``thin_object``."""
    cam = scenario.camera
    return OverheadCamera(thin_object=thin_object,
                          marker=marker_geometry(cam.marker, thin_object),
                          camera_model=overhead_camera_model(cam),
                          finger_radius_m=scenario.contact.finger_radius_m,
                          frame_rate_hz=cam.frame_rate_hz, degradation=cam.degradation,
                          seed=cam.seed, renderer=cam.renderer)


def make_simulation_station(scenario: Scenario) -> Diagram:
    """The simulated station for a validated scenario (vfm_drake.config.load_scenario):
    the fused dynamics or the separate systems (``simulation.fused``) or the multibody
    grasp (``simulation.fidelity: multibody``), and the overhead
    camera with ``camera.mode: rendered``."""
    thin_object = thin_object_from_params(scenario.object)
    builder = DiagramBuilder()
    if scenario.simulation.fidelity == "multibody":
        ports = _add_multibody(builder, scenario, thin_object)
    elif scenario.simulation.fused:
        ports = _add_fused_dynamics(builder, scenario, make_contact_law(scenario, thin_object),
                                    thin_object)
    else:
        ports = _add_separate_systems(builder, scenario, thin_object,
                                      make_contact_law(scenario, thin_object))
    steering_in, motor_in, measured_out, state_out = ports
    builder.ExportInput(steering_in, "steering_angle_command")
    builder.ExportInput(motor_in, "motor_command")
    builder.ExportOutput(measured_out, "steering_angle_measured")
    builder.ExportOutput(state_out, "object_state")
    if scenario.camera.mode == "rendered":
        camera = builder.AddNamedSystem("overhead_camera", make_overhead_camera(
            scenario, thin_object))
        builder.Connect(state_out, camera.GetInputPort("object_state"))
        builder.ExportOutput(camera.GetOutputPort("camera_image"), "camera_image")
    diagram = builder.Build()
    diagram.set_name("vfm_simulation_station")
    return diagram


def _add_fused_dynamics(builder, scenario: Scenario, law, thin_object: ThinObject):
    """FusedVfmDynamics (its outline the object's, for a run's drop test); returns its
    (steering, motor) inputs and (measured angle, object state) outputs."""
    dynamics = builder.AddNamedSystem("vfm_dynamics", FusedVfmDynamics(
        contact_law=law, erm=scenario.erm, steering=scenario.steering,
        initial_state=scenario.initial_state,
        block_period_s=scenario.simulation.fused_block_period_s,
        kernels=scenario.simulation.kernels, outline=thin_object))
    return (dynamics.GetInputPort("steering_angle_command"),
            dynamics.GetInputPort("motor_command"),
            dynamics.GetOutputPort("steering_angle_measured"),
            dynamics.GetOutputPort("object_state"))


def _add_multibody(builder, scenario: Scenario, thin_object: ThinObject):
    """The MultibodyPlant grasp (vfm_drake.plants.multibody_reference) steered by a
    SteeringActuator; returns the same four ports as _add_fused_dynamics."""
    shaft = builder.AddNamedSystem("steering_actuator", SteeringActuator(
        scenario.steering, scenario.initial_state.shaft_angle_rad))
    _, drive = add_multibody_grasp(builder, scenario=scenario, thin_object=thin_object)
    builder.Connect(shaft.GetOutputPort("shaft_state"), drive.GetInputPort("shaft_state"))
    return (shaft.GetInputPort("steering_angle_command"), drive.GetInputPort("motor_command"),
            shaft.GetOutputPort("steering_angle_measured"), drive.GetOutputPort("object_state"))


def _add_separate_systems(builder, scenario: Scenario, thin_object: ThinObject, law):
    """ErmForceSource, SteeringActuator, the fidelity's contact system and PolarObjectPlant,
    connected; returns the same four ports as _add_fused_dynamics."""
    erm = builder.AddNamedSystem("erm_force_source", ErmForceSource(scenario.erm, law.h))
    shaft = builder.AddNamedSystem("steering_actuator", SteeringActuator(
        scenario.steering, scenario.initial_state.shaft_angle_rad))
    plant = builder.AddNamedSystem("object_plant", PolarObjectPlant(
        thin_object, law.h, scenario.initial_state))
    if scenario.simulation.fidelity == "cycle":
        contact = builder.AddNamedSystem("stick_slip_contact", StickSlipContact(
            thin_object, scenario.contact, law.h))
        builder.Connect(erm.GetOutputPort("vibration_force"),
                        contact.GetInputPort("vibration_force"))
    else:
        contact = builder.AddNamedSystem("averaged_contact", AveragedVibrationContact(law))
        builder.Connect(erm.GetOutputPort("rotor_speed"), contact.GetInputPort("rotor_speed"))
    builder.Connect(shaft.GetOutputPort("shaft_state"), contact.GetInputPort("shaft_state"))
    builder.Connect(plant.GetOutputPort("object_cartesian_state"),
                    contact.GetInputPort("object_cartesian_state"))
    builder.Connect(contact.GetOutputPort("contact_wrench"), plant.GetInputPort("contact_wrench"))
    return (shaft.GetInputPort("steering_angle_command"), erm.GetInputPort("motor_command"),
            shaft.GetOutputPort("steering_angle_measured"), plant.GetOutputPort("object_state"))
