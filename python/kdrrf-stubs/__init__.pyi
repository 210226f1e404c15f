"""kdrrf: rearrangement planning (kdRRF, dhRRT) for a Franka Panda pushing objects, with MuJoCo
physics. See docs/python.md.

Type stubs of the compiled module (python/src/*.cpp); python/tests/test_module.py keeps the two in
step."""
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, final

import numpy
from numpy.typing import ArrayLike, NDArray

__version__: str

class Scene:
    """A scene: table, robot, objects, obstacles, goal regions and task (docs/scene-format.md)."""

    @staticmethod
    def from_yaml(text: str, source: str = "<string>", solve_start: bool = True) -> Scene:
        """Parses scene YAML; `source` names it in errors (ValueError 'source:line: field: reason')."""
    def to_yaml(self) -> str:
        """The scene in the file format, every field written out; from_yaml reads it back equal."""
    def save(self, path: str) -> None:
        """Writes the scene file atomically (a valid scene only)."""
    name: str
    @property
    def task_type(self) -> str: ...
    @property
    def task_params(self) -> dict[str, float]: ...
    @property
    def num_objects(self) -> int: ...
    @property
    def objects(self) -> list[dict[str, Any]]:
        """The movable objects as dicts: id, pose (x, y, yaw), size, mass, friction, class, target."""
    @property
    def obstacles(self) -> list[dict[str, Any]]:
        """The static obstacles as dicts: id, pose, size."""
    @property
    def goal_regions(self) -> list[dict[str, Any]]:
        """The goal regions as dicts: class, center (x, y), size (x, y)."""
    @property
    def table(self) -> dict[str, tuple[float, float]]:
        """The table as a dict: center (x, y), size (x, y)."""
    @property
    def base(self) -> tuple[float, float, float]:
        """The robot base's pose (x, y, yaw)."""
    @property
    def initial_joints(self) -> NDArray[numpy.float64] | None:
        """The arm's start joints (7,), or None (solved at start_tool when planning)."""
    @initial_joints.setter
    def initial_joints(self, value: ArrayLike | None) -> None: ...
    @property
    def start_tool(self) -> tuple[float, float, float] | None:
        """The start tool pose (x, y, yaw) in the base's frame, or None (the default, 0.35 m in front)."""
    @start_tool.setter
    def start_tool(self, value: Sequence[float] | NDArray[numpy.float64] | None) -> None: ...
    def __eq__(self, other: Scene) -> bool: ...  # type: ignore[override]
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __copy__(self) -> Scene: ...
    def __repr__(self) -> str: ...

def load_scene(path: str, solve_start: bool = True) -> Scene:
    """Reads a scene file: OSError if it cannot be read, ValueError 'file:line: field: reason' if bad."""

def generate_scene(
    task: str,
    seed: int,
    setup: str = "sim",
    objects: int = 0,
    classes: int = 0,
    obstacles: int = -1,
    friction_cone: str = "pyramidal",
    robot_friction: float = 1.0,
) -> Scene:
    """A seeded scene of the paper's set-ups ('sim' or 'real'), as `kdrrf scene generate` makes it."""

class State:
    """A system state q = (q_R, q_1..q_N): arm joints, object poses and velocities."""

    def __init__(self, robot: ArrayLike, objects: ArrayLike, velocities: ArrayLike | None = None) -> None:
        """robot: 7 joint angles (rad); objects: N x 3 poses (x, y, yaw); velocities: N x 3, default at rest."""
    @property
    def robot(self) -> NDArray[numpy.float64]:
        """Joint angles, shape (7,)."""
    @property
    def objects(self) -> NDArray[numpy.float64]:
        """Object poses (x, y, yaw), shape (N, 3)."""
    @property
    def velocities(self) -> NDArray[numpy.float64]:
        """Object planar velocities, shape (N, 3)."""
    @property
    def num_objects(self) -> int: ...
    def __eq__(self, other: State) -> bool: ...  # type: ignore[override]
    __hash__: ClassVar[None]  # type: ignore[assignment]
    def __repr__(self) -> str: ...

class World:
    """The scene's MuJoCo world as the planner models it, with the transition function Gamma."""

    def __init__(self, scene: Scene, planner: str = "kdrrf", params: dict[str, Any] = {}) -> None: ...
    def initial_state(self) -> State:
        """The scene's start: objects at rest at their poses, the arm at its start joints."""
    def tool_pose(self, state: State) -> tuple[float, float, float]:
        """(x, y, yaw) of the tool centre point at the state's arm joints."""
    def validity(self, state: State) -> str:
        """'Valid', or why the state is outside Q_valid."""
    def rollout(
        self, state: State, twist: Sequence[float] | NDArray[numpy.float64], duration: float
    ) -> dict[str, Any]:
        """Gamma(state, twist, duration): applies the planar twist (vx, vy, omega) of the tool for `duration` s."""
    @property
    def task(self) -> Task:
        """The scene's task (goal, heuristic, gradient)."""
    @property
    def num_objects(self) -> int: ...

class Task:
    """The scene's task: goal g(q), heuristic h(q) and its gradient (paper Sec. III-A)."""

    @property
    def name(self) -> str: ...
    def goal(self, state: State) -> bool:
        """Whether the state satisfies the goal."""
    def heuristic(self, state: State) -> float:
        """h(q) >= 0, lower is closer to the goal."""
    def gradient(self, state: State) -> NDArray[numpy.float64]:
        """dh/d(x, y, yaw) of each object, shape (N, 3)."""

class Segment:
    """One planning cycle's motion: the transit, then the rearranging controls, with the predicted states."""

    @property
    def cycle(self) -> int: ...
    @property
    def transit(self) -> NDArray[numpy.float64]:
        """Joint path (K x 7) from the current arm configuration to the tree's root; empty when there is none."""
    @property
    def controls(self) -> NDArray[numpy.float64]:
        """Planar twists (M x 3: vx, vy in m/s, omega in rad/s) of the tool, world frame."""
    @property
    def duration(self) -> float:
        """Seconds each control is applied for."""
    @property
    def durations(self) -> NDArray[numpy.float64]:
        """The duration of each control (M,)."""
    @property
    def predicted(self) -> list[State]:
        """The planner's predicted kdrrf.State after each control (M of them)."""
    @property
    def root(self) -> State:
        """The tree's root state: objects as observed, the arm where the transit ends."""
    @property
    def predicted_heuristic(self) -> float: ...
    @property
    def tree(self) -> int: ...
    def trajectory(self, rate: float = 1000.0, margin: float = 0.1) -> list[dict[str, Any]]:
        """The transit and the pushes as jerk-limited joint trajectories (docs/robot.md): one dict per part
        with 'kind', 't' (K,), 'q', 'dq', 'ddq' (K x 7), 'duration' and 'peaks'."""

class Executor:
    """Base class of a robot driver: subclass it and implement observe() and execute(segment)."""

    def __init__(self) -> None: ...
    def observe(self) -> tuple[ArrayLike, ArrayLike]:
        """(robot_joints, object_poses): 7 joint angles and an N x 3 array of (x, y, yaw), at rest."""
    def execute(self, segment: Segment) -> dict[str, Any] | None:
        """Moves along the segment; None when everything ran, or a dict of ok, reason, executed_controls, duration_s."""

@final
class SimulatedExecutor(Executor):
    """The library's simulated executor: a second MuJoCo world that may differ from the planner's model."""

    def __init__(
        self,
        scene: Scene,
        *,
        seed: int = 1,
        planner: str = "kdrrf",
        params: dict[str, Any] = {},
        friction_spread: float = 0.0,
        mass_spread: float = 0.0,
        size_spread: float = 0.0,
        position_noise: float = 0.0,
        yaw_noise: float = 0.0,
        disturbance_period: float = 0.0,
        disturbance_speed: float = 0.4,
    ) -> None: ...
    def observe(self) -> tuple[NDArray[numpy.float64], NDArray[numpy.float64]]: ...
    def execute(self, segment: Segment) -> dict[str, Any]: ...
    def true_state(self) -> State:
        """The executor world's true state (no observation noise)."""
    @property
    def time(self) -> float:
        """Seconds of simulated execution so far."""

def planners() -> list[str]:
    """The planner names plan() accepts."""

def params(planner: str = "kdrrf", task: str = "relocating") -> dict[str, dict[str, Any]]:
    """The planner's parameters on that task: {name: {type, value (the default), min, max or choices, help}}."""

def plan(
    scene: Scene,
    planner: str = "kdrrf",
    seed: int = 1,
    budget: float = 60.0,
    params: dict[str, Any] = {},
    executor: Executor | None = None,
    progress: Callable[[dict[str, Any]], object] | None = None,
    threads: int = 1,
) -> dict[str, Any]:
    """Plans and executes the scene's task in closed loop (Alg. 1) and returns the run file's content as a dict."""
