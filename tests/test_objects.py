"""The object catalogue: the paper's masses and sizes, mass properties from the outline,
the tilt force of eq. 7, and the object's prism mesh."""

import math

import numpy as np
import pytest

from vfm_drake.config.objects import OBJECT_CATALOGUE, PLA_DENSITY_KG_M3, get_object
from vfm_drake.errors import InputError
from vfm_drake.physics.thin_object import prism_mesh


def test_paper_masses_and_thicknesses():
    # Table II of the paper.
    assert OBJECT_CATALOGUE["card"].mass_kg == pytest.approx(0.014)
    assert OBJECT_CATALOGUE["card"].thickness_m == pytest.approx(0.76e-3)
    assert OBJECT_CATALOGUE["ruler"].mass_kg == pytest.approx(0.017)
    assert OBJECT_CATALOGUE["ruler"].thickness_m == pytest.approx(0.60e-3)
    assert OBJECT_CATALOGUE["phone"].mass_kg == pytest.approx(0.172)
    assert OBJECT_CATALOGUE["phone"].thickness_m == pytest.approx(7.85e-3)
    # The PLA disk: radius 100 mm, 2 mm thick.
    disk = OBJECT_CATALOGUE["disk"]
    assert disk.mass_kg == pytest.approx(PLA_DENSITY_KG_M3 * math.pi * 0.1 ** 2 * 0.002,
                                         rel=1e-9)
    assert disk.circumradius_m == pytest.approx(0.1, rel=1e-3)


def test_rectangle_sizes():
    rect = OBJECT_CATALOGUE["rectangle"]
    extent = rect.outline_B.max(axis=0) - rect.outline_B.min(axis=0)
    assert sorted(extent) == pytest.approx([0.080, 0.110])
    card = OBJECT_CATALOGUE["card"]
    extent = card.outline_B.max(axis=0) - card.outline_B.min(axis=0)
    assert sorted(extent) == pytest.approx([0.05398, 0.08560])


def test_rotational_inertia_matches_closed_forms():
    disk = OBJECT_CATALOGUE["disk"]
    assert disk.rotational_inertia_kg_m2 == pytest.approx(0.5 * disk.mass_kg * 0.1 ** 2,
                                                          rel=1e-3)
    for name, (a, b) in {"rectangle": (0.110, 0.080), "card": (0.0856, 0.05398),
                         "ruler": (0.180, 0.020), "phone": (0.150, 0.075)}.items():
        obj = OBJECT_CATALOGUE[name]
        assert obj.rotational_inertia_kg_m2 == pytest.approx(
            obj.mass_kg * (a * a + b * b) / 12.0, rel=1e-12), name


@pytest.mark.parametrize("name", sorted(OBJECT_CATALOGUE))
def test_tilt_first_moment_equals_mass_times_distance(name):
    """Eq. 7: m1 r1 - m2 r2, from splitting the outline at the tilt axis, equals M r, so
    f_d = M g r / r_d for any uniform shape (docs/design.md, "Contact law")."""
    obj = OBJECT_CATALOGUE[name]
    rng = np.random.default_rng(7)
    for _ in range(20):
        # A COM position whose contact point still lies inside the outline.
        while True:
            r = rng.uniform(0.0, obj.circumradius_m)
            phi, psi = rng.uniform(-math.pi, math.pi, 2)
            x, y = r * math.cos(phi), r * math.sin(phi)
            if obj.contains_B(*obj.contact_point_B(x, y, psi)):
                break
        assert obj.tilt_first_moment_kg_m(x, y, psi) == pytest.approx(obj.mass_kg * r,
                                                                       rel=1e-9, abs=1e-15)


def test_contains_and_contact_point():
    card = OBJECT_CATALOGUE["card"]
    # COM 40 mm along -x of O, unrotated: the contact is 40 mm along +x of B, inside.
    assert card.contact_point_B(-0.040, 0.0, 0.0) == pytest.approx((0.040, 0.0))
    assert card.contains_B(0.040, 0.0)
    assert not card.contains_B(0.0, 0.030)      # beyond the 27 mm half-width
    # Turned by 90 degrees, the same COM offset puts the contact outside.
    assert not card.contains_B(*card.contact_point_B(-0.040, 0.0, math.pi / 2))


def test_unknown_object_names_the_choices():
    with pytest.raises(InputError, match="disk, rectangle, card, ruler, phone"):
        get_object("spoon")


def test_a_custom_object_from_a_scenario(tmp_path):
    """A scenario may describe its own lamina: the outline is shifted to its centroid and
    gets the same mass properties and tilt force as the catalogue's."""
    from vfm_drake.config import load_scenario
    from vfm_drake.config.objects import thin_object_from_params
    from vfm_drake.experiments.open_loop import drift_velocity_m_s, simulate_open_loop

    path = tmp_path / "tag.yaml"
    path.write_text("object:\n  name: tag\n  outline_m: [[0, 0], [0.06, 0], [0.06, 0.04], "
                    "[0, 0.04]]\n  thickness_m: 0.001\n  mass_kg: 0.008\n")
    scenario = load_scenario(str(path))
    tag = thin_object_from_params(scenario.object)
    assert tag.outline_B.mean(axis=0) == pytest.approx([0.0, 0.0])
    assert tag.rotational_inertia_kg_m2 == pytest.approx(0.008 * (0.06 ** 2 + 0.04 ** 2) / 12)
    assert tag.tilt_first_moment_kg_m(0.01, 0.005, 0.3) == pytest.approx(
        0.008 * math.hypot(0.01, 0.005))
    result = simulate_open_loop(scenario=scenario, frequency_hz=200.0, seconds=0.2,
                                alpha_rad=0.0)
    assert drift_velocity_m_s(result) > 0


@pytest.mark.parametrize("outline, message", [
    ([[0, 0], [0.05, 0]], "3 or more"),
    ([[0, 0], [0, 0.05], [0.05, 0]], "counter-clockwise"),
    ([[0, 0], [0.05, 0], [0.01, 0.01], [0, 0.05]], "convex"),
])
def test_bad_custom_outlines_are_refused(outline, message):
    from vfm_drake.config import ObjectParams
    from vfm_drake.config.objects import thin_object_from_params

    with pytest.raises(ValueError, match=message):
        thin_object_from_params(ObjectParams("bad", outline, 0.001, 0.01))


@pytest.mark.parametrize("name", ["disk", "card"])
def test_prism_mesh_is_the_outline_extruded_closed_and_outward(name):
    """The mesh both drawings use: the outline at z = 0 and at the thickness, every edge
    shared by exactly two triangles (closed), and a volume by the divergence theorem of
    area x thickness, positive (outward normals)."""
    thin_object = OBJECT_CATALOGUE[name]
    n = len(thin_object.outline_B)
    vertices, triangles = prism_mesh(thin_object.outline_B, thin_object.thickness_m)
    assert vertices.shape == (2 * n, 3) and triangles.shape == (4 * n - 4, 3)
    np.testing.assert_array_equal(vertices[:n, :2], thin_object.outline_B)
    np.testing.assert_array_equal(vertices[n:, :2], thin_object.outline_B)
    assert set(vertices[:n, 2]) == {0.0} and set(vertices[n:, 2]) == {thin_object.thickness_m}
    edges = {}
    for a, b, c in triangles:
        for e in ((a, b), (b, c), (c, a)):
            edges[tuple(sorted(e))] = edges.get(tuple(sorted(e)), 0) + 1
    assert set(edges.values()) == {2}
    v = vertices[triangles]
    volume = np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0
    assert volume == pytest.approx(thin_object.area_m2 * thin_object.thickness_m, rel=1e-9)
