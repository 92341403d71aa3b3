"""SpriteRenderer against RenderEngineVtk rendering each frame: the same picture but along
the outlines, and the estimator's errors as the pose_noise model says for both."""

import math

import numpy as np
import pytest

from vfm_drake.config import load_scenario
from vfm_drake.config.objects import thin_object_from_params
from vfm_drake.estimation.factory import make_marker_solver
from vfm_drake.experiments.perception_check import render_frames, sample_survey_poses
from vfm_drake.perception.camera_model import overhead_camera_model
from vfm_drake.perception.marker import marker_plane_height_m
from vfm_drake.station import make_overhead_camera
from vfm_drake.systems.sprite_renderer import SUPERSAMPLE, plane_to_image


def _frames(scenario, renderer, poses):
    scenario.camera.renderer = renderer
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    return [frame.copy() for _, frame, _ in
            render_frames(camera, poses, scenario.camera.frame_rate_hz)]


@pytest.mark.parametrize("object_name", ["disk", "phone"])
def test_the_sprite_frame_is_the_rendered_frame_but_along_the_outlines(object_name):
    """Undegraded frames at poses over the survey disc: the grey levels agree to under a
    level on average, and the pixels that differ by more than 20 levels (the outlines'
    and the marker's edges, where a point sample and an area average differ) are under
    1 % of the image."""
    scenario = load_scenario()
    scenario.object.name = object_name
    d = scenario.camera.degradation
    d.resolution_scale, d.blur_sigma_px, d.noise_sigma_levels, d.exposure_gain = 1, 0, 0, 1
    poses = sample_survey_poses(scenario, 3, np.random.default_rng(8))
    for vtk, sprite in zip(_frames(scenario, "vtk", poses), _frames(scenario, "sprite", poses)):
        difference = np.abs(vtk[..., :3].astype(int) - sprite[..., :3]).max(axis=2)
        assert difference.mean() < 1.0
        assert np.mean(difference > 20) < 0.01
        assert (sprite[..., 3] == 255).all()


@pytest.mark.parametrize("renderer", ["sprite", "vtk"])
def test_both_renderers_give_the_pose_noise_models_errors(renderer):
    """With the default degradation, 40 frames of the disk: the mean COM error is the
    pose_noise model's sigma sqrt(pi / 2) and the orientation RMS its sigma, within 30 %
    (the model was fitted to the rendered frames; tests/test_perception_rendered.py)."""
    scenario = load_scenario()
    poses = sample_survey_poses(scenario, 40, np.random.default_rng(12))
    solver = make_marker_solver(scenario)
    errors = []
    for (r, phi, psi), frame in zip(poses, _frames(scenario, renderer, poses)):
        m = solver.measure(frame)
        assert m is not None
        errors.append((m.r_m * math.cos(m.phi_rad) - r * math.cos(phi),
                       m.r_m * math.sin(m.phi_rad) - r * math.sin(phi),
                       math.remainder(m.psi_rad - psi, math.tau)))
    errors = np.array(errors)
    sigma = scenario.camera.pose_noise
    assert np.hypot(errors[:, 0], errors[:, 1]).mean() == pytest.approx(
        sigma.position_sigma_m * math.sqrt(math.pi / 2.0), rel=0.3)
    assert math.sqrt(np.mean(errors[:, 2] ** 2)) == pytest.approx(
        math.radians(sigma.orientation_sigma_deg), rel=0.3)


def test_the_disks_picture_is_centred_on_its_projected_com_at_every_orientation():
    """The disk's picture (the pixels that differ from the background) has its centroid
    on the projection of the COM at eight orientations, within 0.04 px on each axis. An
    even box filter of the sprite left uncompensated shifts the picture by half a sprite
    pixel, 0.5 / SUPERSAMPLE = 0.125 image px along each sprite axis (0.13 mm at 640x480),
    an offset fixed in the object's frame that turns with it; the binary mask's own
    quantisation on a disk 60 px across is about 0.01 px."""
    scenario = load_scenario()
    thin_object = thin_object_from_params(scenario.object)
    renderer = make_overhead_camera(scenario, thin_object).GetSubsystemByName(
        "sprite_renderer")
    model = overhead_camera_model(scenario.camera)
    to_image = plane_to_image(np.asarray(model.camera_matrix, float), model.X_CO,
                              marker_plane_height_m(thin_object))
    background = renderer.compose(10.0, 10.0, 0.0)[..., :3]  # the disk out of view
    x, y = 0.01, -0.005
    com = to_image @ [x, y, 1.0]
    for psi in np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False):
        picture = (renderer.compose(x, y, psi)[..., :3] != background).any(axis=2)
        v, u = np.nonzero(picture)
        offset = np.array([u.mean(), v.mean()]) - com[:2] / com[2]
        assert np.abs(offset).max() < 0.04 < 0.5 / SUPERSAMPLE, (psi, offset)


def test_an_unknown_renderer_is_refused():
    scenario = load_scenario()
    scenario.camera.renderer = "ray_tracer"
    with pytest.raises(ValueError, match="renderer = 'ray_tracer'"):
        make_overhead_camera(scenario, thin_object_from_params(scenario.object))


def test_a_view_too_narrow_for_a_sprite_renders_each_frame():
    """A 1 degree view shows the disk 100 times magnified: its sprite would be 55000 px
    across, so the frames are rendered directly."""
    scenario = load_scenario()
    scenario.camera.vertical_fov_deg = 1.0
    camera = make_overhead_camera(scenario, thin_object_from_params(scenario.object))
    assert camera.HasSubsystemNamed("rgbd_sensor")
    assert not camera.HasSubsystemNamed("sprite_renderer")
