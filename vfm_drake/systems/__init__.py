"""The simulation station's LeafSystems: the ERM force source, the steering actuator, the
contact laws (cycle-resolved and averaged), the fused dynamics, and the overhead camera
with its scene, its exposure-time pose source and its image degradation. The object's
plant is in vfm_drake.plants; the kernels they call are in vfm_drake.physics."""
