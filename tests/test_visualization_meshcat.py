"""The Meshcat visualiser and the HTML replay: what a user opening the replay gets."""

import math

import cv2
import numpy as np
import pytest
from meshcat_html import html_commands
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from vfm_drake.cli import main
from vfm_drake.config import InitialState, MarkerParams, ObjectParams
from vfm_drake.config.objects import get_object
from vfm_drake.perception.marker import aruco_dictionary, marker_geometry
from vfm_drake.physics.thin_object import prism_mesh
from vfm_drake.station import make_simulation_station
from vfm_drake.visualization.meshcat_visualizer import VfmMeshcatVisualizer, add_vfm_visualizer
from vfm_drake.visualization.outputs import write_html_atomic

GOAL = (0.020, math.radians(60.0), math.radians(30.0))


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat(0)


def _animation_track(commands, path, name):
    animation = [c for c in commands if c["type"] == "set_animation"]
    assert len(animation) == 1, "the replay holds one animation"
    for entry in animation[0]["animations"]:
        if entry["path"] == path:
            for track in entry["clip"]["tracks"]:
                if track["name"] == name:
                    return track["keys"]
    raise AssertionError(f"no {name} track for {path}")


@pytest.fixture(scope="module")
def replay(meshcat, tmp_path_factory):
    """A 0.3 s run of the card pushed outward, drawn with a goal, as an HTML replay."""
    from vfm_drake.config import load_scenario

    scenario = load_scenario()
    scenario.object = ObjectParams(name="card")
    scenario.simulation.fidelity = "averaged"
    scenario.initial_state = InitialState(r_m=0.005, phi_rad=math.radians(30),
                                          shaft_angle_rad=math.radians(30))
    meshcat.Delete()
    builder = DiagramBuilder()
    station = builder.AddSystem(make_simulation_station(scenario))
    motor = builder.AddSystem(ConstantVectorSource([240.0, 1.0, 0.1]))
    shaft = builder.AddSystem(ConstantVectorSource([math.radians(30)]))
    builder.Connect(motor.get_output_port(), station.GetInputPort("motor_command"))
    builder.Connect(shaft.get_output_port(), station.GetInputPort("steering_angle_command"))
    add_vfm_visualizer(builder, meshcat, get_object("card"),
                       pose_output_port=station.GetOutputPort("object_state"),
                       steering_output_port=station.GetOutputPort("steering_angle_measured"),
                       contact=scenario.contact, marker=scenario.camera.marker, goal=GOAL)
    simulator = Simulator(builder.Build())
    meshcat.StartRecording(frames_per_second=30.0)
    simulator.AdvanceTo(0.3)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    final = station.GetOutputPort("object_state").Eval(
        station.GetMyContextFromRoot(simulator.get_context()))
    path = tmp_path_factory.mktemp("replay") / "run.html"
    write_html_atomic(meshcat, str(path))
    return path, final.copy()


def test_the_replay_holds_the_object_and_the_goal(replay):
    path, final = replay
    html = path.read_text()
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200]
    commands = html_commands(html)
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {"/vfm/object/plate", "/vfm/object/marker", "/vfm/goal/plate",
            "/vfm/vfm/arrow/head", "/vfm/passive_finger/ball"} <= objects
    goal_pose = [c for c in commands if c["type"] == "set_transform" and c["path"] == "/vfm/goal"]
    matrix = np.array(goal_pose[-1]["matrix"]).reshape(4, 4).T  # column-major
    expected = [GOAL[0] * math.cos(GOAL[1]), GOAL[0] * math.sin(GOAL[1])]
    np.testing.assert_allclose(matrix[:2, 3], expected, atol=1e-9)
    assert math.atan2(matrix[1, 0], matrix[0, 0]) == pytest.approx(GOAL[2])


def test_the_replay_animates_the_object_along_its_path(replay):
    path, final = replay
    commands = html_commands(path.read_text())
    keys = _animation_track(commands, "/vfm/object", ".position")
    assert len(keys) >= 9  # 30 frames a second for 0.3 s
    first, last = np.array(keys[0]["value"]), np.array(keys[-1]["value"])
    r, phi = final[0], final[1]
    np.testing.assert_allclose(first[:2], [0.005 * math.cos(math.radians(30)),
                                           0.005 * math.sin(math.radians(30))], atol=1e-6)
    np.testing.assert_allclose(last[:2], [r * math.cos(phi), r * math.sin(phi)], atol=1e-3)
    assert np.linalg.norm(last - first) > 0.005  # it moved, and the replay shows it
    # The COM trail grows in the replay: its pieces appear one after another.
    trail = [e["path"] for e in [c for c in commands if c["type"] == "set_animation"][0]
             ["animations"] if e["path"].startswith("/vfm/trail/0")]
    assert len(trail) >= 2


def test_the_replay_opens_offline(replay):
    html = replay[0].read_text()
    assert "<script src=" not in html.replace(" ", "")
    assert "meshcat" in html.lower() and "three" in html.lower()


def test_simulate_html_flag_writes_a_replay(tmp_path):
    out = tmp_path / "run.html"
    assert main(["simulate", "--object", "card", "--theta-deg", "0", "--frequency-hz", "240",
                 "--r0-mm", "5", "--seconds", "0.2", "--fidelity", "averaged",
                 "--html", str(out), "--quiet"]) == 0
    commands = html_commands(out.read_text())
    assert len(_animation_track(commands, "/vfm/object", ".position")) >= 6
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


def test_the_visualizer_draws_an_estimate(meshcat):
    """On the hardware station the pose is the camera estimate (r, phi, psi)."""
    meshcat.Delete()
    builder = DiagramBuilder()
    estimate = builder.AddSystem(ConstantVectorSource([0.01, 0.5, 0.2]))
    visualizer = add_vfm_visualizer(builder, meshcat, get_object("disk"),
                                    pose_output_port=estimate.get_output_port())
    assert visualizer.get_pose_input_port().get_name() == "estimated_state"
    assert visualizer.get_steering_input_port() is None
    diagram = builder.Build()
    Simulator(diagram).Initialize()
    assert meshcat.HasPath("/vfm/object/plate")
    assert not meshcat.HasPath("/vfm/vfm/arrow")


def test_a_pose_port_of_another_size_is_refused(meshcat):
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource([0.0, 0.0]))
    with pytest.raises(ValueError, match="size 2"):
        add_vfm_visualizer(builder, meshcat, get_object("disk"),
                           pose_output_port=source.get_output_port())
    with pytest.raises(ValueError, match="pose_input"):
        VfmMeshcatVisualizer(meshcat, get_object("disk"), pose_input="pose")


def drawn_mesh(commands, path):
    """Vertices (N, 3), triangles (T, 3) and vertex colours (N, 3) or None of the mesh
    the replay sets at ``path``."""
    sets = [c for c in commands if c["type"] == "set_object" and c["path"] == path]
    assert len(sets) == 1, f"{path} is set once"
    data = sets[0]["object"]["geometries"][0]["data"]
    colours = data["attributes"].get("color")
    return (data["attributes"]["position"]["array"].reshape(-1, 3),
            data["index"]["array"].reshape(-1, 3),
            None if colours is None else colours["array"].reshape(-1, 3))


def test_the_plate_is_the_outline_extruded_to_its_thickness(replay):
    vertices, triangles, _ = drawn_mesh(html_commands(replay[0].read_text()),
                                        "/vfm/object/plate")
    card = get_object("card")
    expected_vertices, expected_triangles = prism_mesh(card.outline_B, card.thickness_m)
    np.testing.assert_allclose(vertices, expected_vertices, atol=1e-7)  # float32 in the page
    np.testing.assert_array_equal(triangles, expected_triangles)


@pytest.mark.parametrize("marker", [
    MarkerParams(),  # the default scenario's: DICT_4X4_50, id 0, the automatic 40 mm
    MarkerParams(dictionary="DICT_5X5_100", id=42, size_m=0.025, offset_m=[0.012, -0.006],
                 yaw_deg=30.0),
])
def test_the_drawn_marker_is_the_scenarios(meshcat, marker):
    """The marker drawn on the object is the one the camera sees: read back from the page,
    its squares lie where the scenario puts the marker (offset, yaw, on the label's face),
    span its size, and are an image that cv2.aruco decodes, in the scenario's dictionary,
    as its id, upright."""
    card = get_object("card")
    geometry = marker_geometry(marker, card)
    meshcat.Delete()
    visualizer = VfmMeshcatVisualizer(meshcat, card, marker=marker, draw_steering=False,
                                      set_camera=False)
    simulator = Simulator(visualizer)
    visualizer.get_pose_input_port().FixValue(simulator.get_mutable_context(), [0.0] * 6)
    simulator.Initialize()
    vertices_B, triangles, colours = drawn_mesh(html_commands(meshcat.StaticHtml()),
                                                "/vfm/object/marker")
    assert vertices_B[:, 2] == pytest.approx(card.thickness_m + 1e-4)
    p_M = geometry.X_BM.inverse().multiply(np.column_stack(
        [vertices_B[:, :2], np.zeros(len(vertices_B))]).T).T
    half = geometry.size_m / 2
    assert p_M[:, 0].min() == pytest.approx(-half, abs=1e-6)
    assert p_M[:, 0].max() == pytest.approx(half, abs=1e-6)
    assert p_M[:, 1].min() == pytest.approx(-half, abs=1e-6)
    assert p_M[:, 1].max() == pytest.approx(half, abs=1e-6)
    # Each triangle's shade, painted into the module grid (rows down M's -y).
    k = geometry.modules
    centres = p_M[triangles].mean(axis=1)
    cols = np.floor((centres[:, 0] + half) / geometry.size_m * k).astype(int)
    rows = np.floor((half - centres[:, 1]) / geometry.size_m * k).astype(int)
    grid = np.zeros((k, k), np.uint8)
    grid[rows, cols] = np.where(colours[triangles[:, 0], 0] > 0.5, 255, 0)
    px = 12
    image = cv2.copyMakeBorder(np.repeat(np.repeat(grid, px, axis=0), px, axis=1),
                               2 * px, 2 * px, 2 * px, 2 * px, cv2.BORDER_CONSTANT, value=255)
    detector = cv2.aruco.ArucoDetector(aruco_dictionary(marker.dictionary))
    corners, ids, _ = detector.detectMarkers(image)
    assert ids is not None and ids.ravel().tolist() == [marker.id]
    assert corners[0][0, 0] == pytest.approx([2 * px, 2 * px], abs=2)  # top-left first


def test_a_replay_starts_the_motion_when_the_object_starts_moving(meshcat):
    """An object held still (vibration paused) and then moving: the replay keeps it still
    until it moves instead of spreading the move over the pause."""
    meshcat.Delete()
    visualizer = VfmMeshcatVisualizer(meshcat, get_object("card"), draw_steering=False,
                                      set_camera=False)
    context = visualizer.CreateDefaultContext()
    port = visualizer.get_pose_input_port()
    meshcat.StartRecording(frames_per_second=10.0)
    for t, r in ((0.0, 0.01), (0.1, 0.01), (0.2, 0.01), (0.3, 0.01), (0.4, 0.02)):
        context.SetTime(t)
        port.FixValue(context, [r, 0.0, 0.0, 0.0, 0.0, 0.0])
        visualizer.ForcedPublish(context)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    keys = _animation_track(html_commands(meshcat.StaticHtml()), "/vfm/object", ".position")
    x_at = {key["time"]: key["value"][0] for key in keys}
    assert x_at[3] == pytest.approx(0.01) and x_at[4] == pytest.approx(0.02)
