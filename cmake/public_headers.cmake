# The public headers: what a user needs to load or generate a scene, build a world, plan, execute,
# and read, write and draw a run, with every header those include, and the generated version.h. They are
# installed under include/kdrrf/; the others (the benchmark harness, the CLI, the renderer's and the
# tag detector's internals) stay private. scripts/install-test.sh compiles each one alone against the
# installed tree, so a public header that includes a private one fails there.
set(KDRRF_PUBLIC_HEADERS
  kdrrf/execution/camera_executor.h
  kdrrf/execution/closed_loop.h
  kdrrf/execution/executor.h
  kdrrf/execution/full_executor.h
  kdrrf/execution/run_json.h
  kdrrf/execution/simulated_executor.h
  kdrrf/execution/simulated_run.h
  kdrrf/model/camera_spec.h
  kdrrf/model/geometry.h
  kdrrf/model/mujoco_support.h
  kdrrf/model/panda.h
  kdrrf/model/random.h
  kdrrf/model/scene.h
  kdrrf/model/scene_io.h
  kdrrf/perception/camera_perception.h
  kdrrf/perception/camera_renderer.h
  kdrrf/perception/headless_gl.h
  kdrrf/perception/image.h
  kdrrf/perception/perception_log.h
  kdrrf/perception/tag_detector.h
  kdrrf/perception/tagged_world.h
  kdrrf/planners/contact_exit.h
  kdrrf/planners/forest.h
  kdrrf/planners/forest_planner.h
  kdrrf/planners/forest_settings.h
  kdrrf/planners/joint_path.h
  kdrrf/planners/motion_segment.h
  kdrrf/planners/params.h
  kdrrf/planners/planner_parameters.h
  kdrrf/planners/planner_preset.h
  kdrrf/planners/planner_registry.h
  kdrrf/planners/root_sampler.h
  kdrrf/planners/state_metric.h
  kdrrf/planners/termination.h
  kdrrf/planners/transit_params.h
  kdrrf/planners/transit_planner.h
  kdrrf/planners/worker_pool.h
  kdrrf/tasks/scene_generator.h
  kdrrf/tasks/start_configuration.h
  kdrrf/tasks/task.h
  kdrrf/tasks/task_registry.h
  kdrrf/viz/render_run.h
  kdrrf/viz/run_file.h
  kdrrf/world/free_space_check.h
  kdrrf/world/full_world.h
  kdrrf/world/kinematics.h
  kdrrf/world/object_freeze.h
  kdrrf/world/state.h
  kdrrf/world/transition.h
  kdrrf/world/world.h
)
