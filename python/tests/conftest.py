"""Shared fixtures: a small hand-written scene (two objects, no joint angles) that kdRRF solves in a
second or two, so that the suite stays fast."""
import os
import sys

import pytest

import kdrrf

SOURCE_DIR = os.environ.get("KDRRF_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# A hand-written scene without joint angles (scenes/hand-written.yaml); line 5 is the robot's push
# height: tests insert robot.start_tool before it.
with open(os.path.join(SOURCE_DIR, "scenes", "hand-written.yaml")) as f:
    SMALL_SCENE = f.read()


@pytest.fixture
def small_scene():
    return kdrrf.Scene.from_yaml(SMALL_SCENE, "small.yaml")


@pytest.fixture
def small_scene_text():
    return SMALL_SCENE


@pytest.fixture
def source_dir():
    return os.path.abspath(SOURCE_DIR)


@pytest.fixture
def python():
    return sys.executable
