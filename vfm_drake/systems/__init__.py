"""Drake LeafSystems of the VFM station and its controller side."""
