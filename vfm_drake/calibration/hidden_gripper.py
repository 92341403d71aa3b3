"""The issue's hidden gripper, the recovery studies' truth (tests/test_probe_identify.py,
tests/test_probe_sil.py, examples/sil_recovery.py): the eccentric moment x1.3, mu_s 0.5,
mu_k 0.42, grip 0.7 N, patch radius 1.2 mm; and the SIL's scenario of it, behind a
640x480 camera at 30 Hz (the sprite renderer keeps the SIL real time; at 320x240 the
30 px marker's detection biased the fields by 5-8 %: docs/calibration.md)."""

HIDDEN_FIELDS = {"erm.eccentric_moment_kg_m": 1.56e-6, "contact.static_friction": 0.5,
                 "contact.kinetic_friction": 0.42, "contact.grip_force_n": 0.7,
                 "contact.contact_patch_radius_m": 0.0012}
# The accuracy: each field within 10 %, the patch radius within 20 %.
TOLERANCE = {field: 0.20 if field == "contact.contact_patch_radius_m" else 0.10
             for field in HIDDEN_FIELDS}

SIL_SCENARIO_YAML = """\
erm: {eccentric_moment_kg_m: 1.56e-6}
contact: {static_friction: 0.5, kinetic_friction: 0.42, grip_force_n: 0.7,
          contact_patch_radius_m: 0.0012}
camera:
  mode: rendered
  frame_rate_hz: 30.0
  width_px: 640
  height_px: 480
  degradation: {resolution_scale: 1.0, blur_sigma_px: 0.5}
"""
