"""Scenes from Python: round trips, start joints solved by IK, bad content as ValueError with the
scene file's file:line: field: reason, and a file that cannot be read as OSError of its errno."""
import errno
import os

import numpy as np
import pytest

import kdrrf


def test_generated_scene_round_trips():
    scene = kdrrf.generate_scene("sorting", 3, setup="real")
    again = kdrrf.Scene.from_yaml(scene.to_yaml())
    assert again == scene
    assert again.to_yaml() == scene.to_yaml()
    assert scene.task_type == "sorting" and scene.num_objects == 6


def test_file_round_trip(tmp_path, small_scene):
    path = tmp_path / "s.yaml"
    small_scene.save(str(path))
    assert kdrrf.load_scene(str(path)) == small_scene
    assert path.read_text() == small_scene.to_yaml()


def test_generate_is_deterministic_and_seeded():
    a = kdrrf.generate_scene("relocating", 5, objects=6)
    assert kdrrf.generate_scene("relocating", 5, objects=6) == a
    assert kdrrf.generate_scene("relocating", 6, objects=6) != a


def test_generate_sets_the_physics_on_the_same_layout():
    pyramidal = kdrrf.generate_scene("relocating", 5, objects=6)
    elliptic = kdrrf.generate_scene("relocating", 5, objects=6, friction_cone="elliptic", robot_friction=0.5)
    assert elliptic != pyramidal
    assert "friction_cone: elliptic" in elliptic.to_yaml() and "robot_friction: 0.5" in elliptic.to_yaml()
    assert "friction_cone" not in pyramidal.to_yaml() and "robot_friction" not in pyramidal.to_yaml()
    # Only the physics line differs: the same objects where they were.
    differ = [(a, b) for a, b in zip(pyramidal.to_yaml().splitlines(), elliptic.to_yaml().splitlines()) if a != b]
    assert len(differ) == 1 and differ[0][0].startswith("physics:")
    with pytest.raises(ValueError, match="friction_cone"):
        kdrrf.generate_scene("relocating", 5, friction_cone="round")
    with pytest.raises(ValueError, match="robot_friction"):
        kdrrf.generate_scene("relocating", 5, robot_friction=-1)


def test_start_joints_solved_when_absent(small_scene_text):
    raw = kdrrf.Scene.from_yaml(small_scene_text, "s.yaml", solve_start=False)
    assert raw.initial_joints is None
    solved = kdrrf.Scene.from_yaml(small_scene_text, "s.yaml")
    assert solved.initial_joints.shape == (7,)
    # The default start tool pose: 0.35 m in front of the base, at the push height.
    x, y, yaw = kdrrf.World(solved).tool_pose(kdrrf.World(solved).initial_state())
    assert (x, y) == pytest.approx((0.35, 0.0), abs=1e-3)
    assert yaw == pytest.approx(np.pi / 2, abs=1e-2)


def test_bad_scene_raises_value_error_with_line(tmp_path, small_scene_text):
    path = tmp_path / "bad.yaml"
    path.write_text(small_scene_text.replace("{id: b, pose: [0.55, 0.22, 0.0]}", "{id: b, pose: [0.55, 0.22, 0.0], mass: -1}"))
    with pytest.raises(ValueError) as e:
        kdrrf.load_scene(str(path))
    assert str(e.value) == f"{path}:8: objects[1].mass: must be greater than 0, got -1"


def test_unreachable_start_tool_raises_with_line(tmp_path, small_scene_text):
    path = tmp_path / "far.yaml"
    path.write_text(small_scene_text.replace("  push_height", "  start_tool: [1.4, 0.0, 0.0]\n  push_height"))
    with pytest.raises(ValueError, match=rf"^{path}:5: robot\.start_tool: .*cannot reach"):
        kdrrf.load_scene(str(path))


@pytest.mark.parametrize("solve_start", [True, False])
def test_missing_file_raises_file_not_found(tmp_path, solve_start):
    path = str(tmp_path / "none.yaml")
    with pytest.raises(FileNotFoundError) as e:
        kdrrf.load_scene(path, solve_start=solve_start)
    assert e.value.errno == errno.ENOENT and e.value.filename == path
    assert path in str(e.value) and "cannot open the file" in str(e.value)


def test_directory_raises_is_a_directory_error(tmp_path):
    with pytest.raises(IsADirectoryError) as e:
        kdrrf.load_scene(str(tmp_path))
    assert e.value.errno == errno.EISDIR and e.value.filename == str(tmp_path)
    assert str(tmp_path) in str(e.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root can read a file without read permission")
def test_unreadable_file_raises_permission_error(tmp_path, small_scene_text):
    path = tmp_path / "locked.yaml"
    path.write_text(small_scene_text)
    path.chmod(0)
    try:
        with pytest.raises(PermissionError) as e:
            kdrrf.load_scene(str(path))
    finally:
        path.chmod(0o600)
    assert e.value.errno == errno.EACCES and e.value.filename == str(path)
    assert str(path) in str(e.value) and "cannot open the file" in str(e.value)


def test_scene_accessors(small_scene):
    assert small_scene.name == "hand-written"
    assert [o["id"] for o in small_scene.objects] == ["a", "b"]
    assert small_scene.objects[0]["target"] is True
    assert small_scene.task_params["goal_radius"] == 0.06
    assert small_scene.start_tool is None
    small_scene.start_tool = (0.33, 0.0, 1.5)
    assert kdrrf.Scene.from_yaml(small_scene.to_yaml()).start_tool == (0.33, 0.0, 1.5)
