"""The hardware side of the station: systems that talk to real devices."""
