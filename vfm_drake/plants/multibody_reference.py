"""The grasp in Drake's MultibodyPlant: a reference for the cycle law's normal direction.

``simulation.fidelity: multibody`` (docs/multibody.md). Bodies, z along the grasp axis
(up, away from the VFM), O at the pad's undeformed top:

- the object: the scenario's lamina (its outline extruded, a rigid hydroelastic Convex)
  on a PlanarJoint (x, y, psi in O) and a PrismaticJoint along z, its normal DOF. Its tilt
  is no DOF: what supports a tilt is the finger's rim (eq. 7), a second contact that the
  paper only balances quasi-statically; the tilt couple f_d = M g r / r_d is applied as a
  force pressing the object down, as eq. 6 adds it (GraspDrive).
- the pad: a sphere of the finger's radius r_d capping the shaft, compliant hydroelastic,
  so that the patch, its pressure distribution and hence the torsional friction come out of
  the contact model. It hangs on three PD-controlled joints, SAP's implicit actuators: the
  shaft's revolute joint about z follows the steering actuator's angle, and two slides
  (along the shaft direction and along z) carry the pad. Under the force drive (the
  default, ``simulation.multibody_drive``) the slides are the ERM housing's compliant
  mount (erm.mount_*: their PD gains, desired state zero), the pad is the housing's mass
  (erm.housing_mass_kg) and the rotor's force of eqs. 3-4 is their feedforward; under the
  orbit drive they are stiff followers carrying the pad on GraspDrive's orbit.
- the passive finger: an 8 mm steel roller ball (2.1 g) on a z slide pressing the object
  with f_b through the grip's stiffness and damping (the scenario's contact.grip_*); its
  contact is point contact and frictionless, since the ball rolls (a rigid steel ball on a
  rigid object has no hydroelastic representation, and its patch does not matter here).

The pad's sleeve is matched to the cycle law's: the hydroelastic modulus gives the sleeve's
tangent stiffness k_c at the static load F_0 = f_b + M g (a hydroelastic sphere on a plane
carries F = pi E delta^2, so E = k_c^2 / (4 pi F_0)), and SAP's linear dissipation (it
ignores Hunt-Crossley's) has the relaxation time d F_0 / k_c, the cycle law's damping at
rest. SAP uses the kinetic friction coefficient only: stick is regularised, not Coulomb's
mu_s cone (compare with mu_s = mu_k).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.common import MemoryFile
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Convex,
    InMemoryMesh,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    PdControllerGains,
    PlanarJoint,
    PrismaticJoint,
    PrismaticSpring,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.physics.thin_object import STANDARD_GRAVITY_M_S2, ThinObject, prism_mesh
from vfm_drake.plants.grasp_drive import GraspDrive

# The roller ball: 8 mm steel (7850 kg/m^3), 2.1 g; a steel ball on a polymer plate is
# far stiffer than the TPU sleeve (Hertz, ~1e6 N/m at 1 N): ours, 1e6 N/m.
BALL_RADIUS_M = 0.004
BALL_MASS_KG = 4.0 / 3.0 * math.pi * BALL_RADIUS_M ** 3 * 7850.0
BALL_STIFFNESS_N_M = 1.0e6
# The orbit drive's bodies' masses [kg]: any, since SAP's PD actuators with feedforward
# make them follow the orbit (ours; the object's ~1 N against 3.5e7 N/m moves the pad by
# 30 nm, 0.2 % of the disk's 15 um orbit), and its slides' PD gains [N/m, N s/m]: a 3 kHz,
# critically damped follower, ten times the fastest vibration.
ORBIT_SLIDE_MASS_KG = 0.05
ORBIT_PAD_MASS_KG = 0.05
ORBIT_SLIDE_GAINS = (3.5e7, 3.7e3)
# The force drive's carriage between the two slides [kg]: 1 % of the default housing, so
# that the housing's mass moves alike along both (ours).
FORCE_SLIDE_MASS_KG = 4.0e-5
# The shaft, which only turns [kg]: any (ours), and its PD gains [N m/rad, N m s/rad]: a
# 200 Hz follower of a shaft whose loop has a 10 Hz
# bandwidth.
SHAFT_MASS_KG = 0.05
SHAFT_GAINS = (16.0, 0.025)


@dc.dataclass(frozen=True)
class GraspLayout:
    """What GraspDrive needs of the plant: the drive ("force" or "orbit"), the plant's
    state size, the object's planar joint's first position and velocity index in the
    state (q then v), the object's body index, the masses the pad's slides carry [kg],
    and the force drive's mount preload along z [N] (f_b + M g)."""

    drive: str
    state_size: int
    object_q: int
    object_v: int
    object_body_index: object
    slide_mass_kg: float
    pad_mass_kg: float
    mount_preload_n: float


def sleeve_modulus_pa(stiffness_n_m: float, load_n: float) -> float:
    """The hydroelastic modulus [Pa] of a sphere whose tangent stiffness on a plane is
    ``stiffness_n_m`` at ``load_n``: F = pi E delta^2, dF/ddelta = 2 sqrt(pi E F)."""
    return stiffness_n_m ** 2 / (4.0 * math.pi * load_n)


def _prism_obj(thin_object: ThinObject) -> MemoryFile:
    """The object's outline extruded about its mid-plane, as an OBJ file in memory."""
    vertices, faces = prism_mesh(thin_object.outline_B, thin_object.thickness_m)
    vertices = vertices - np.array([0.0, 0.0, 0.5 * thin_object.thickness_m])
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return MemoryFile("\n".join(lines) + "\n", ".obj", f"{thin_object.name}.obj")


def _inertia(mass, unit_inertia) -> SpatialInertia:
    return SpatialInertia(mass, np.zeros(3), unit_inertia)


def _contact_properties(*, hunt_crossley_s_m: float, relaxation_time_s: float,
                        stiffness: float, friction: CoulombFriction) -> ProximityProperties:
    """A geometry's contact material: the Hunt-Crossley dissipation [s/m] (which SAP
    ignores), SAP's relaxation time [s], the point-contact stiffness [N/m] and friction."""
    props = ProximityProperties()
    AddContactMaterial(dissipation=hunt_crossley_s_m, point_stiffness=stiffness,
                       friction=friction, properties=props)
    props.AddProperty("material", "relaxation_time", relaxation_time_s)
    return props


def add_multibody_grasp(builder, *, scenario, thin_object: ThinObject):
    """Adds the grasp (a MultibodyPlant with its SceneGraph, SAP, hydroelastic at the pad)
    and its GraspDrive to ``builder``, starting from the scenario's initial positions (at
    rest). Returns (plant, drive): the drive's input ports ``motor_command`` and
    ``shaft_state`` and its ``object_state`` output are for the station to connect."""
    contact, sim = scenario.contact, scenario.simulation
    h = sim.multibody_time_step_s
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=h, discrete_contact_approximation="sap",
        contact_model="hydroelastic_with_fallback"), builder)
    mass, r_d = thin_object.mass_kg, contact.finger_radius_m
    load = contact.grip_force_n + mass * STANDARD_GRAVITY_M_S2
    indent = math.sqrt(load / (math.pi * sleeve_modulus_pa(contact.pad_stiffness_n_m, load)))
    friction = CoulombFriction(contact.static_friction, contact.kinetic_friction)
    relaxation = contact.pad_dissipation_s_m * load / contact.pad_stiffness_n_m
    world = plant.world_frame()

    # The object: planar joint, then its normal slide.
    obj_instance = plant.AddModelInstance("object")
    carriage = plant.AddRigidBody("object_carriage", obj_instance,
                                  _inertia(1e-6, UnitInertia.SolidSphere(1e-3)))
    t = thin_object.thickness_m
    inertia_z = thin_object.rotational_inertia_kg_m2 / mass
    body = plant.AddRigidBody("object", obj_instance, SpatialInertia(
        mass, np.zeros(3), UnitInertia(0.5 * inertia_z, 0.5 * inertia_z, inertia_z)))
    planar = plant.AddJoint(PlanarJoint("object_planar", world, carriage.body_frame()))
    normal = plant.AddJoint(PrismaticJoint("object_normal", carriage.body_frame(),
                                           body.body_frame(), [0.0, 0.0, 1.0]))
    props = _contact_properties(hunt_crossley_s_m=contact.pad_dissipation_s_m,
                                relaxation_time_s=relaxation, stiffness=1e7, friction=friction)
    AddRigidHydroelasticProperties(props)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Convex(InMemoryMesh(
        mesh_file=_prism_obj(thin_object))), "object", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), Convex(InMemoryMesh(
        mesh_file=_prism_obj(thin_object))), "object", [0.9, 0.8, 0.6, 1.0])

    # The pad: shaft (revolute z), slide along the shaft, slide along z, the sphere.
    erm, drive_kind = scenario.erm, sim.multibody_drive
    if drive_kind == "force":
        slide_mass, pad_mass = FORCE_SLIDE_MASS_KG, erm.housing_mass_kg
        slide_gains = (erm.mount_stiffness_n_m, erm.mount_damping_n_s_m)
    else:
        slide_mass, pad_mass, slide_gains = ORBIT_SLIDE_MASS_KG, ORBIT_PAD_MASS_KG, \
            ORBIT_SLIDE_GAINS
    vfm = plant.AddModelInstance("vfm")
    shaft = plant.AddRigidBody("shaft", vfm, _inertia(
        SHAFT_MASS_KG, UnitInertia.SolidSphere(1e-3)))
    slide = plant.AddRigidBody("slide", vfm, _inertia(
        slide_mass, UnitInertia.SolidSphere(1e-3)))
    pad = plant.AddRigidBody("pad", vfm, _inertia(pad_mass, UnitInertia.SolidSphere(r_d)))
    joints = [plant.AddJoint(RevoluteJoint("shaft", world, shaft.body_frame(), [0, 0, 1])),
              plant.AddJoint(PrismaticJoint("pad_along", shaft.body_frame(),
                                            slide.body_frame(), [1, 0, 0])),
              plant.AddJoint(PrismaticJoint("pad_normal", slide.body_frame(),
                                            pad.body_frame(), [0, 0, 1]))]
    for joint, (kp, kd) in zip(joints, (SHAFT_GAINS, slide_gains, slide_gains)):
        actuator = plant.AddJointActuator(joint.name(), joint)
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    props = _contact_properties(hunt_crossley_s_m=contact.pad_dissipation_s_m,
                                relaxation_time_s=relaxation, stiffness=1e7, friction=friction)
    AddCompliantHydroelasticProperties(
        resolution_hint=math.sqrt(2.0 * r_d * indent) / sim.multibody_patch_elements,
        hydroelastic_modulus=sleeve_modulus_pa(contact.pad_stiffness_n_m, load),
        properties=props)
    pad_pose = RigidTransform([0.0, 0.0, -r_d])
    plant.RegisterCollisionGeometry(pad, pad_pose, Sphere(r_d), "pad", props)
    plant.RegisterVisualGeometry(pad, pad_pose, Sphere(r_d), "pad", [0.2, 0.2, 0.8, 1.0])

    # The passive finger: the ball on a z slide, f_b from a constant effort, k_g and c_g.
    grip = plant.AddModelInstance("grip")
    ball = plant.AddRigidBody("ball", grip, _inertia(
        BALL_MASS_KG, UnitInertia.SolidSphere(BALL_RADIUS_M)))
    ball_slide = plant.AddJoint(PrismaticJoint(
        "ball_normal", world, ball.body_frame(), [0.0, 0.0, 1.0],
        damping=contact.grip_damping_n_s_m))
    ball_rest = t - indent + BALL_RADIUS_M  # on the object's top face at rest
    plant.AddForceElement(PrismaticSpring(ball_slide, ball_rest, contact.grip_stiffness_n_m))
    plant.AddJointActuator("grip", ball_slide)
    props = _contact_properties(hunt_crossley_s_m=contact.pad_dissipation_s_m,
                                relaxation_time_s=relaxation, stiffness=BALL_STIFFNESS_N_M,
                                friction=CoulombFriction(0, 0))
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(BALL_RADIUS_M), "ball",
                                    props)
    plant.Finalize()

    # The start: the object at rest on the sleeve indented by F_0's delta, the shaft at
    # its initial angle, the pad at its mount's rest or its orbit's phase 0.
    s = scenario.initial_state
    planar.set_default_pose([s.r_m * math.cos(s.phi_rad), s.r_m * math.sin(s.phi_rad)],
                            s.psi_rad)
    normal.set_default_translation(0.5 * t - indent)
    ball_slide.set_default_translation(ball_rest)
    joints[0].set_default_angle(s.shaft_angle_rad)
    if drive_kind == "orbit":
        joints[1].set_default_translation(erm.eccentric_moment_kg_m / mass)

    layout = GraspLayout(
        drive=drive_kind, state_size=plant.num_multibody_states(),
        object_q=planar.position_start(), object_v=plant.num_positions() + planar.velocity_start(),
        object_body_index=body.index(), slide_mass_kg=slide_mass + pad_mass,
        pad_mass_kg=pad_mass, mount_preload_n=load)
    drive = builder.AddNamedSystem("grasp_drive", GraspDrive(
        erm=scenario.erm, thin_object=thin_object, finger_radius_m=r_d, layout=layout,
        time_step_s=h))
    builder.Connect(plant.get_state_output_port(), drive.GetInputPort("plant_state"))
    builder.Connect(drive.GetOutputPort("vfm_desired_state"),
                    plant.get_desired_state_input_port(vfm))
    builder.Connect(drive.GetOutputPort("vfm_feedforward"), plant.get_actuation_input_port(vfm))
    builder.Connect(drive.GetOutputPort("applied_forces"),
                    plant.get_applied_spatial_force_input_port())
    press = builder.AddNamedSystem("grip_preload", ConstantVectorSource(
        [BALL_MASS_KG * STANDARD_GRAVITY_M_S2 - contact.grip_force_n]))
    builder.Connect(press.get_output_port(), plant.get_actuation_input_port(grip))
    return plant, drive
