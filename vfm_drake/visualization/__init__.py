"""Visualisation of the VFM station: a Meshcat visualiser system (meshcat_visualizer.py)
and matplotlib figures of runs and campaigns (plots.py)."""
