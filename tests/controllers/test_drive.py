"""The drivers: time accounting, the common success rule, the SimPy process."""

import dataclasses

import numpy as np
import pytest
import simpy

from mission.controllers.base import AlignTask, Controller, Measure, MoveTo
from mission.controllers.drive import Episode, align_process, run_trial
from mission.controllers.oracle import Oracle
from mission.scenario import load_scenario
from mission.source.model import SourceModel


def _setup(offset=(10.0, -5.0, 200.0)):
    s = load_scenario("scenarios/leo.yaml")
    model = SourceModel.from_config(s.source, s.bench)
    bench = model.bench(model.crystal.peak_brightness_temperature_C())
    bench.optimum_offset_um = offset
    bench.position = (40.0, 1.0, 1000.0)
    task = AlignTask(bench.max_rate_hz, float(bench.detector.rate(0.0)), bench.z0_um, bench.stage, bench.position, truth=bench.optimum_position())
    return bench, task


def _episode(controller, bench, task, rng):
    """Run a controller through the driver step by step (run_trial reports the oracle's bound instead)."""
    episode = Episode(controller, bench, task, rng)
    while not episode.done:
        episode.step()
    return episode.result


class Scripted(Controller):
    name = "scripted"

    def __init__(self, requests):
        self.requests = requests

    def run(self, task, rng):
        for req in self.requests:  # noqa: UP028 - yield from a list would not pass .send() replies through
            yield req


def test_time_is_the_sum_of_moves_and_gates():
    bench, task = _setup()
    start = bench.position
    target = (40.0, 1.0, 1100.0)  # 100 um axial at 50 um/s + 0.5 s settling
    res = run_trial(Scripted([Measure(10.0), MoveTo(*target), Measure(5.0)]), bench, task, np.random.default_rng(0))
    assert res.moves == 1 and res.measurements == 2 and not res.aligned
    assert res.move_s == pytest.approx(100 / 50 + 0.5)
    assert res.elapsed_s == pytest.approx(15.0 + 2.5)
    assert bench.position != start


def test_success_is_the_first_measurement_at_90_percent():
    bench, task = _setup()
    res = _episode(Oracle(), bench, task, np.random.default_rng(1))
    assert res.aligned and res.measurements == 1
    assert res.time_to_align_s == pytest.approx(res.move_s + 100 / task.target_rate_hz)
    assert res.final_efficiency == pytest.approx(1.0)


def test_time_limit_stops_a_controller_that_never_aligns():
    bench, task = _setup()

    class Forever(Controller):
        def run(self, task, rng):
            while True:
                yield Measure(100.0)

    res = run_trial(Forever(), bench, task, np.random.default_rng(2))
    assert not res.aligned and res.time_to_align_s is None
    assert res.elapsed_s == pytest.approx(3600.0) and res.measurements == 36


def test_simpy_process_takes_the_same_time_on_the_clock():
    bench, task = _setup()
    env = simpy.Environment()
    proc = env.process(align_process(env, Oracle(), bench, task, np.random.default_rng(1)))
    env.run()
    res = proc.value
    assert res is not None and res.aligned and env.now == pytest.approx(res.time_to_align_s)
    bench2, task2 = _setup()
    assert _episode(Oracle(), bench2, task2, np.random.default_rng(1)).time_to_align_s == pytest.approx(env.now)


def test_short_lucky_readings_are_confirmed_by_the_referee():
    import dataclasses

    bench, task = _setup(offset=(0.0, 0.0, 0.0))
    task = dataclasses.replace(task, success_min_counts=10_000)
    # A lateral offset where the registered rate is ~86 % of the maximum: short gates cross 90 % by luck.
    r = 21.44 * np.sqrt(-np.log(0.845))
    reads = [MoveTo(r, 0.0, bench.z0_um)] + [Measure(0.002) for _ in range(3000)]
    res = run_trial(Scripted(reads), bench, task, np.random.default_rng(4))
    lucky = task.target_rate_hz * 0.002  # ~34 counts: a 1-sigma fluctuation is 17 %
    assert lucky < 100 and not res.aligned
    unrefereed = dataclasses.replace(task, success_min_counts=0)
    bench.position = (0.0, 0.0, bench.z0_um)
    assert run_trial(Scripted(reads), bench, unrefereed, np.random.default_rng(4)).aligned  # the flaw it guards against
    # At the optimum the same short reading is confirmed, and the confirmation's time is paid.
    bench, task = _setup(offset=(0.0, 0.0, 0.0))
    task = dataclasses.replace(task, success_min_counts=10_000)
    res = run_trial(Scripted([MoveTo(0.0, 0.0, bench.z0_um), Measure(0.002)]), bench, task, np.random.default_rng(4))
    assert res.aligned
    assert res.time_to_align_s == pytest.approx(res.move_s + 0.002 + 10_000 / task.target_rate_hz)


def test_the_next_gate_is_known_before_it_runs_and_runs_unchanged():
    # The mission's scheduler asks how long the next count takes (so that a window ends before a count that
    # would overrun it); asking fetches the request without executing it, and the next step executes exactly it.
    bench, task = _setup()
    episode = Episode(Scripted([Measure(10.0), MoveTo(40.0, 1.0, 1100.0), Measure(5.0)]), bench, task, np.random.default_rng(0))
    assert episode.next_gate_s() == 10.0 and episode.next_gate_s() == 10.0  # asking twice fetches once
    assert episode.result.measurements == 0 and episode.clock_s == 0.0  # nothing ran
    assert episode.step() == pytest.approx(10.0) and episode.result.measurements == 1
    assert episode.next_gate_s() == 0.0  # a move counts nothing
    assert episode.step() == pytest.approx(100 / 50 + 0.5) and episode.result.moves == 1
    assert episode.next_gate_s() == 5.0 and episode.step() == pytest.approx(5.0)
    assert episode.next_gate_s() == 0.0 and episode.done  # the script ended while being asked


class Seen(Controller):
    """Remembers the task it was started with."""

    name = "seen"

    def run(self, task, rng):
        self.task = task
        while True:
            yield Measure(1.0)


def test_the_controller_starts_with_the_task_of_its_first_request():
    # In the mission a recalibration is asked for at one time and its first window may open much later (the
    # battery below the floor), when the crystal's predicted c_max has moved: the scheduler updates the
    # episode's task as the window opens, and the controller must start from that task, not the request's.
    bench, task = _setup()
    ctrl = Seen()
    episode = Episode(ctrl, bench, dataclasses.replace(task, max_rate_hz=0.07 * task.max_rate_hz), np.random.default_rng(0))
    episode.task = task  # the window opens: the crystal is warm again
    episode.step()
    assert ctrl.task.max_rate_hz == task.max_rate_hz


def test_an_unstarted_episode_reports_no_controller_fields():
    # A controller's record fields (sac_mission's "fallback") describe its last attempt; a recalibration whose
    # window never opened must not inherit them.
    class Flagged(Seen):
        def episode_record(self):
            return {"fallback": True}

    bench, task = _setup()
    assert Episode(Flagged(), bench, task, np.random.default_rng(0)).controller_record() == {}
