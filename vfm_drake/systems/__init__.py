"""The station's physics as Drake LeafSystems: the ERM force source, the steering actuator,
the contact laws, the fused dynamics and the overhead camera."""
