"""Plan a generated scene with kdRRF and draw the tool path and the objects from above.
Usage: PYTHONPATH=build/python python3 examples/plan_and_plot.py [OBJECTS BUDGET_S OUTPUT.png]"""
import sys

import matplotlib
matplotlib.use("Agg")  # headless: write a file, no window
import matplotlib.pyplot as plt

import kdrrf

objects, budget, output = (int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]) if len(sys.argv) > 3 else (8, 60.0, "plan.png")
scene = kdrrf.generate_scene("relocating", seed=1, objects=objects)
run = kdrrf.plan(scene, planner="kdrrf", seed=1, budget=budget)
t = run["trajectory"]  # NumPy columns: tcp is frames x 4, objects frames x N x 3
fig, ax = plt.subplots(figsize=(6, 6))
ax.plot(t["tcp"][:, 0], t["tcp"][:, 1], "k-", lw=0.8, label="tool path")
ax.scatter(t["objects"][0, :, 0], t["objects"][0, :, 1], c="lightgray", label="objects, start")
ax.scatter(t["objects"][-1, :, 0], t["objects"][-1, :, 1], c="tab:blue", label="objects, end")
for o in scene.obstacles:
    ax.add_patch(plt.Rectangle((o["pose"][0] - o["size"][0] / 2, o["pose"][1] - o["size"][1] / 2), *o["size"][:2], color="tab:red"))
ax.set_aspect("equal"), ax.legend(fontsize=8), ax.set_title(f"{scene.name}: {run['outcome']}, {run['num_actions']} actions")
fig.savefig(output, dpi=120)
print(f"{run['outcome']}: {run['num_actions']} actions, {run['planning_time_s']:.1f} s planning -> {output}")
