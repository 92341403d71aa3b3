"""Pure-Python physics kernels of the VFM: scalar functions with no Drake in them.

The LeafSystems in vfm_drake.systems and vfm_drake.plants call these kernels once per step;
the fused station dynamics (vfm_drake.systems.fused_dynamics) calls the very same kernels in
a tight loop, so both paths compute the same trajectory.
"""
