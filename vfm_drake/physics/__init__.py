"""Pure-Python physics kernels of the VFM: plain functions and small classes with no Drake
systems in them (the thin object's geometry, the ERM, the steering loop, the contact laws,
the planar body, the workspace).

The LeafSystems in vfm_drake.systems and vfm_drake.plants call these kernels once per step;
the fused station dynamics (vfm_drake.systems.fused_dynamics) calls the very same kernels in
a tight loop, so both paths compute the same trajectory.
"""
