# The default scenario. Every field and its source is documented in vfm_drake/config/schema.py;
# a user's --scenario file overrides only what it names.
object:
  name: disk
simulation:
  fidelity: cycle
