"""Pure-Python physics kernels of the VFM: plain functions and small classes with no Drake
systems in them (the thin object's geometry, the ERM, the steering loop, the contact laws,
the planar body, the workspace, the fused block loop).

The LeafSystems in vfm_drake.systems and vfm_drake.plants call these kernels once per step;
the fused station dynamics (vfm_drake.systems.fused_dynamics) runs the very same kernels in
one loop per block (physics/fused_block.py), interpreted or compiled by numba
(physics/jit.py), so every path computes the same trajectory.
"""
