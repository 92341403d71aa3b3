"""Thin objects as uniform laminae, and the plane geometry they need.

Each object is a uniform lamina: an outline polygon in its body frame B (origin at the COM,
x along the long side), a thickness and a mass. Mass properties and the tilt force of eq. 7
are computed from the polygon, so any outline added here gets them for free.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

STANDARD_GRAVITY_M_S2 = 9.80665


def polygon_area_centroid(p_B: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area [m^2] and centroid [m] of a simple polygon (vertices counter-clockwise)."""
    x, y = p_B[:, 0], p_B[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    if area == 0.0:
        return 0.0, np.zeros(2)
    cx = ((x + xn) * cross).sum() / (6.0 * area)
    cy = ((y + yn) * cross).sum() / (6.0 * area)
    return float(area), np.array([cx, cy])


def polygon_polar_moment(p_B: np.ndarray) -> float:
    """Polar second moment of area about B's origin, integral of (x^2 + y^2) dA [m^4]."""
    x, y = p_B[:, 0], p_B[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    ixx = ((y * y + y * yn + yn * yn) * cross).sum() / 12.0
    iyy = ((x * x + x * xn + xn * xn) * cross).sum() / 12.0
    return float(ixx + iyy)


def clip_polygon_half_plane(p_B: np.ndarray, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The part of a convex or simple polygon where (p - point) . normal >= 0
    (Sutherland-Hodgman against one edge); may be empty (shape (0, 2))."""
    out = []
    n = len(p_B)
    d = (p_B - point) @ normal
    for i in range(n):
        j = (i + 1) % n
        if d[i] >= 0:
            out.append(p_B[i])
        if (d[i] >= 0) != (d[j] >= 0):
            t = d[i] / (d[i] - d[j])
            out.append(p_B[i] + t * (p_B[j] - p_B[i]))
    return np.array(out).reshape(-1, 2)


@dc.dataclass(frozen=True)
class ThinObject:
    """A thin uniform lamina held between the VFM and the passive finger.

    Attributes:
        name: catalogue key.
        outline_B: (N, 2) outline vertices [m] in body frame B, counter-clockwise, COM at
            the origin. Must be convex (all catalogue objects are).
        thickness_m: plate thickness [m].
        mass_kg: mass [kg].
    """

    name: str
    outline_B: np.ndarray
    thickness_m: float
    mass_kg: float

    @property
    def area_m2(self) -> float:
        return polygon_area_centroid(self.outline_B)[0]

    @property
    def rotational_inertia_kg_m2(self) -> float:
        """Moment of inertia about the normal axis through the COM [kg m^2]."""
        return self.mass_kg / self.area_m2 * polygon_polar_moment(self.outline_B)

    @property
    def circumradius_m(self) -> float:
        """Distance from the COM to the farthest vertex [m]."""
        return float(np.max(np.hypot(self.outline_B[:, 0], self.outline_B[:, 1])))

    def contains_B(self, qx: float, qy: float) -> bool:
        """Whether point (qx, qy) [m] of frame B lies inside the outline (boundary counts)."""
        rr = qx * qx + qy * qy
        if rr <= self._inradius_sq:
            return True
        if rr > self._circumradius_sq:
            return False
        for ex, ey, nx, ny in self._edges:
            if (qx - ex) * nx + (qy - ey) * ny > 0.0:
                return False
        return True

    def __post_init__(self):
        outline = np.asarray(self.outline_B, dtype=float)
        if outline.ndim != 2 or outline.shape[1] != 2 or len(outline) < 3:
            raise ValueError(f"object {self.name}: outline must be 3 or more (x, y) vertices")
        area, centroid = polygon_area_centroid(outline)
        if area <= 0:
            raise ValueError(f"object {self.name}: outline must be counter-clockwise")
        if np.linalg.norm(centroid) > 1e-9:
            raise ValueError(f"object {self.name}: outline centroid must be at the origin")
        e1 = np.roll(outline, -1, axis=0) - outline  # each edge and the next one
        e2 = np.roll(e1, -1, axis=0)
        turns = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        if np.any(turns < -1e-15):
            raise ValueError(f"object {self.name}: outline must be convex")
        object.__setattr__(self, "outline_B", outline)
        edges = []
        for i in range(len(outline)):
            a, b = outline[i], outline[(i + 1) % len(outline)]
            t = b - a
            n = np.array([t[1], -t[0]]) / np.hypot(*t)  # outward for CCW polygons
            edges.append((a[0], a[1], n[0], n[1]))
        object.__setattr__(self, "_edges", tuple(edges))
        # Distance from the COM to the nearest edge [m]: points closer are inside.
        object.__setattr__(self, "inradius_m", float(min(_edge_distances(outline))))
        object.__setattr__(self, "_inradius_sq", self.inradius_m ** 2)
        object.__setattr__(self, "_circumradius_sq", self.circumradius_m ** 2)

    def contact_point_B(self, x: float, y: float, psi: float) -> tuple[float, float]:
        """The VFM contact (origin of O) in body frame B, for the COM at (x, y) [m] in O
        and orientation psi [rad]: p_BO = R(psi)^T (-p_OCom)."""
        c, s = math.cos(psi), math.sin(psi)
        return -(c * x + s * y), -(-s * x + c * y)

    def tilt_first_moment_kg_m(self, x: float, y: float, psi: float) -> float:
        """m1 r1 - m2 r2 of eq. 7 [kg m]: the two sides of the object about the tilt axis,
        the line through the contact perpendicular to the contact-to-COM direction, each
        side's mass times its centroid's distance from that axis. Computed by splitting the
        outline; for any uniform shape it equals M r (tests/test_objects.py)."""
        r = math.hypot(x, y)
        if r == 0.0:
            return 0.0
        q = np.array(self.contact_point_B(x, y, psi))
        d = -q / np.linalg.norm(q)  # from the contact towards the COM, in B
        density = self.mass_kg / self.area_m2
        moments = []
        for normal in (d, -d):
            side = clip_polygon_half_plane(self.outline_B, q, normal)
            if len(side) < 3:
                moments.append(0.0)
                continue
            area, centroid = polygon_area_centroid(side)
            moments.append(density * area * abs(float((centroid - q) @ normal)))
        m1r1, m2r2 = max(moments), min(moments)
        return m1r1 - m2r2


def _edge_distances(outline: np.ndarray) -> list[float]:
    out = []
    for i in range(len(outline)):
        a, b = outline[i], outline[(i + 1) % len(outline)]
        t = b - a
        out.append(abs(a[0] * t[1] - a[1] * t[0]) / np.hypot(*t))
    return out


def rectangle_outline(length_m: float, width_m: float) -> np.ndarray:
    """Counter-clockwise rectangle centred at the origin, length along x."""
    a, b = length_m / 2.0, width_m / 2.0
    return np.array([[-a, -b], [a, -b], [a, b], [-a, b]])


def disk_outline(radius_m: float, sides: int = 256) -> np.ndarray:
    """Regular polygon with ``sides`` vertices whose area equals the circle's."""
    # Scale the circumradius so the polygon's area matches pi R^2 exactly.
    k = math.sqrt(2.0 * math.pi / (sides * math.sin(2.0 * math.pi / sides)))
    t = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
    return radius_m * k * np.column_stack([np.cos(t), np.sin(t)])


def prism_mesh(outline_B: np.ndarray, thickness_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The triangle mesh of a convex outline (N, 2) [m], counter-clockwise, extruded from
    z = 0 to z = thickness_m: vertices (2N, 3) [m], the bottom's then the top's, and
    triangles (4N - 4, 3) of vertex indices, counter-clockwise seen from outside (outward
    normals): fans on the bottom and top faces, two triangles per side."""
    outline = np.asarray(outline_B, dtype=float)
    n = len(outline)
    vertices = np.vstack([np.column_stack([outline, np.zeros(n)]),
                          np.column_stack([outline, np.full(n, thickness_m)])])
    faces = [(0, i + 1, i) for i in range(1, n - 1)]  # bottom, facing -z
    faces += [(n, n + i, n + i + 1) for i in range(1, n - 1)]  # top, facing +z
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j, n + j), (i, n + j, n + i)]
    return vertices, np.array(faces, dtype=np.int32)
