"""Data files shipped with the package: the default scenario and the averaged-model
calibration table."""
