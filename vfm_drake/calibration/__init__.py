"""Calibrating the model to a real gripper (issue 16): the probe protocol and its run
(``vfm-drake probe``), reading its LCM log, and the parameter identification from it
(``vfm-drake identify``); docs/calibration.md."""
