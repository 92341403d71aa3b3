"""The catalogue of thin objects from the paper (vfm_drake.physics.thin_object's laminae).

Sources of the dimensions (paper, section III, Tables I-II):

- ``disk``: PLA, radius 100 mm, 2 mm thick (paper). Mass from PLA's 1240 kg/m^3.
- ``rectangle``: 80 x 110 mm plate (paper); printed like the disk, so PLA, 2 mm (ours).
- ``card``: 0.76 mm, 14 g (paper); 85.60 x 53.98 mm, the ISO/IEC 7810 ID-1 size.
- ``ruler``: steel, 0.60 mm, 17 g (paper); 20 mm wide, from its 20 mm max r_c in
  Table II, and 180 mm long, which with steel's 7850 kg/m^3 gives the paper's 17 g.
- ``phone``: 7.85 mm, 172 g (paper); 150 x 75 mm, a 6.1-inch phone whose width matches the
  75 mm max r_c of Table II.
"""

from __future__ import annotations

import numpy as np

from vfm_drake.errors import InputError
from vfm_drake.physics.thin_object import (
    ThinObject,
    disk_outline,
    polygon_area_centroid,
    rectangle_outline,
)

PLA_DENSITY_KG_M3 = 1240.0


def _by_density(name, outline, thickness_m, density_kg_m3) -> ThinObject:
    area, _ = polygon_area_centroid(outline)
    return ThinObject(name, outline, thickness_m, density_kg_m3 * area * thickness_m)


OBJECT_CATALOGUE: dict[str, ThinObject] = {
    "disk": _by_density("disk", disk_outline(0.100), 0.002, PLA_DENSITY_KG_M3),
    "rectangle": _by_density("rectangle", rectangle_outline(0.110, 0.080), 0.002,
                             PLA_DENSITY_KG_M3),
    "card": ThinObject("card", rectangle_outline(0.08560, 0.05398), 0.00076, 0.014),
    "ruler": ThinObject("ruler", rectangle_outline(0.180, 0.020), 0.00060, 0.017),
    "phone": ThinObject("phone", rectangle_outline(0.150, 0.075), 0.00785, 0.172),
}


def thin_object_from_params(params) -> ThinObject:
    """The ThinObject a scenario's ObjectParams describes: the catalogue entry, or the custom
    outline shifted to put its centroid at the origin. Raises ValueError for a bad
    outline."""
    if not params.outline_m:
        return get_object(params.name)
    outline = np.asarray(params.outline_m, dtype=float)
    if outline.ndim != 2 or outline.shape[1] != 2 or len(outline) < 3:
        raise ValueError("needs 3 or more [x, y] vertices")
    _, centroid = polygon_area_centroid(outline)
    return ThinObject(params.name, outline - centroid, params.thickness_m, params.mass_kg)


def get_object(name: str) -> ThinObject:
    """The catalogue object ``name``; raises InputError listing the known names."""
    try:
        return OBJECT_CATALOGUE[name]
    except KeyError:
        raise InputError(f"--object {name!r} is unknown: must be one of "
                         + ", ".join(OBJECT_CATALOGUE)) from None
