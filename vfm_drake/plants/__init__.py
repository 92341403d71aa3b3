"""The object's planar plant."""
