"""The plants of the grasped object: PolarObjectPlant, the planar rigid body of eqs. 11-13
that the simulation station integrates.

A package of its own, as the project's layout names it: a multibody reference plant of the
object (issue 15) is to join it here, beside the station's other LeafSystems in
vfm_drake.systems.
"""
