"""plan releases the GIL, and Ctrl-C (KeyboardInterrupt) cancels it cleanly."""
import signal
import threading
import time

import kdrrf

# A harder scene: 12 objects and obstacles, which kdRRF does not solve within a few seconds.
HARD = dict(task="relocating", seed=1, objects=12)


def test_gil_is_released_while_planning():
    scene = kdrrf.generate_scene(**HARD)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.monotonic()
    r = kdrrf.plan(scene, seed=1, budget=1.0, params={"record_forest": False})
    end = time.monotonic()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # With the GIL held for the whole second, the other thread could not have ticked at all (a C++
    # call that holds it does not give it up at Python's switch interval). Released, it ticks
    # about every millisecond, or every few on a loaded machine: ten ticks tell the two apart.
    assert r["planning_time_s"] >= 1.0
    assert len(during) > 10, len(during)


def test_keyboard_interrupt_cancels_the_run():
    scene = kdrrf.generate_scene(**HARD)
    timer = threading.Timer(1.0, lambda: signal.raise_signal(signal.SIGINT))
    start = time.monotonic()
    timer.start()
    r = kdrrf.plan(scene, seed=1, budget=60.0)
    elapsed = time.monotonic() - start
    timer.join()
    assert r["outcome"] == "cancelled" and r["success"] is False
    assert elapsed < 10.0, elapsed
    assert r["planning_time_s"] < 10.0


class Interrupted(kdrrf.Executor):
    def __init__(self, scene):
        super().__init__()
        self.sim = kdrrf.SimulatedExecutor(scene)

    def observe(self):
        return self.sim.observe()

    def execute(self, segment):
        raise KeyboardInterrupt


def test_keyboard_interrupt_in_an_executor_cancels(small_scene):
    r = kdrrf.plan(small_scene, budget=30, executor=Interrupted(small_scene))
    assert r["outcome"] == "cancelled"
    assert r["num_cycles"] == 1


def test_exception_in_progress_is_raised(small_scene):
    def progress(cycle):
        raise ValueError("stop here")

    try:
        kdrrf.plan(small_scene, budget=30, progress=progress)
    except ValueError as e:
        assert str(e) == "stop here"
    else:
        raise AssertionError("no exception")
