"""The examples run as a user runs them (small scenes, short budgets)."""
import os
import re
import subprocess
import sys


def run_example(source_dir, tmp_path, name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, os.path.join(source_dir, "examples", name), *args], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)


def test_plan_and_plot(source_dir, tmp_path):
    r = run_example(source_dir, tmp_path, "plan_and_plot.py", "3", "5", "p.png")
    assert r.returncode == 0, r.stderr
    png = (tmp_path / "p.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10000


def test_robot_executor(source_dir, tmp_path):
    r = run_example(source_dir, tmp_path, "robot_executor.py", "--objects", "3", "--budget", "5")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "cycle 0:" in r.stdout
    assert "segments" in r.stdout
    assert re.search(r"\b[1-9][0-9]* joint commands sent .* all within the limits", r.stdout), r.stdout
