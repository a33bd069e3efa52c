"""The heuristic alignment algorithm: every branch of Supplementary Note 2 is a behaviour.

Each test builds the leo scenario's bench with the optimum where the branch needs it and
drives the HA with a small recording driver (or ``run_trial``), then checks the requests
and the branch events the controller logged.
"""

import dataclasses
import math

import numpy as np
import pytest

from mission.controllers.base import AlignTask, Measure, MoveTo, Reading
from mission.controllers.config import HAConfig
from mission.controllers.drive import run_trial
from mission.controllers.heuristic import HeuristicController, w_statistic
from mission.errors import ScenarioError
from mission.scenario import load_scenario
from mission.schema import parse
from mission.source.bench import cartesian, cylindrical
from mission.source.model import SourceModel

_SCENARIO = load_scenario("scenarios/leo.yaml")
_MODEL = SourceModel.from_config(_SCENARIO.source, _SCENARIO.bench)
_TEMP_C = _MODEL.crystal.peak_brightness_temperature_C()


def _setup(offset=(0.0, 0.0, 0.0), start_xy=(0.0, 0.0), start_dz=0.0, success_fraction=0.9, time_limit_s=3600.0):
    """The leo bench with its optimum at ``(0, 0, Z0) + offset`` and the fibre at ``start_xy``, ``Z0 + start_dz``.

    ``success_fraction=2`` makes the target unreachable, so the HA runs on through its branches.
    """
    bench = _MODEL.bench(_TEMP_C)
    bench.optimum_offset_um = tuple(offset)
    r, th = cylindrical(*start_xy)
    bench.position = bench.stage.clip(r, th, bench.z0_um + start_dz)
    task = AlignTask(
        max_rate_hz=bench.max_rate_hz,
        noise_rate_hz=float(bench.detector.rate(0.0)),
        z0_um=bench.z0_um,
        stage=bench.stage,
        start=bench.position,
        success_fraction=success_fraction,
        time_limit_s=time_limit_s,
    )
    return bench, task


# Benches built for the branches the leo bench never reaches (there, >= 18 500 counts per 31 s gate).
def _dim(bench):
    """A dim source on a dark detector: the pump 500x weaker (40 signal counts/s at the peak), 5 dark counts/s.

    (A cooled SNSPD's dark rate is of that order.) At these rates the count floors (5000 / 500)
    and the 60 s time limits bind: a full 60 s gate holds at most ~2700 counts.
    """
    bench.source_rate_hz /= 500.0
    bench.detector = dataclasses.replace(bench.detector, dark_count_rate_hz=5.0, background_rate_hz=0.0)
    return bench


def _bright_background(bench):
    """Stray light of 10^6 counts/s (50 ns dead time, SNSPD-like): the signal is 2 % of the rate."""
    bench.detector = dataclasses.replace(bench.detector, background_rate_hz=1.0e6, dead_time_s=50e-9)
    return bench


def _task(bench, success_fraction=2.0, time_limit_s=3600.0):
    return AlignTask(
        max_rate_hz=bench.max_rate_hz,
        noise_rate_hz=float(bench.detector.rate(0.0)),
        z0_um=bench.z0_um,
        stage=bench.stage,
        start=bench.position,
        success_fraction=success_fraction,
        time_limit_s=time_limit_s,
    )


def _drive(ha, bench, task, seed=0, max_requests=400, until=None, before=None):
    """Run the HA's requests on the bench, recording ``(request, reply, events so far)``.

    No success rule: stops after ``max_requests``, when the generator ends, or once
    ``until(events)`` holds; ``before(events, bench)`` runs before each request (to drift the bench).
    """
    rng = np.random.default_rng(seed)
    gen = ha.run(task, rng)
    log, reply = [], None
    for _ in range(max_requests):
        try:
            req = gen.send(reply)
        except StopIteration:
            break
        if before is not None:
            before(ha.events, bench)
        if isinstance(req, MoveTo):
            bench.move_to(req.r_um, req.theta_rad, req.z_um)
            reply = bench.position
        else:
            n, dt = bench.measure(rng, req.integration_s, req.min_counts)
            reply = Reading(int(n), float(dt), bench.position)
        log.append((req, reply, len(ha.events)))
        if until is not None and until(ha.events):
            break
    gen.close()
    return log


def _moves(log):
    return [req for req, *_ in log if isinstance(req, MoveTo)]


def _first(events, kind):
    return next(i for i, e in enumerate(events) if e[0] == kind)


# --- the decision metric --------------------------------------------------------------------
def test_w_statistic_matches_the_papers_formula_by_hand():
    # N = 400 in 1 s against N_prev = 100 in 1 s: ln 4 / sqrt(1/100 + 1/400) = 1.386294 / 0.111803.
    assert w_statistic(400, 1.0, 100, 1.0, pseudo_count=0) == pytest.approx(12.39940, abs=1e-4)
    # Equal rates over different gates: ln 2 - ln 2 = 0.
    assert w_statistic(200, 2.0, 100, 1.0, pseudo_count=0) == pytest.approx(0.0, abs=1e-12)
    # A lower rate is negative: ln(50/100) - ln(1/2) = 0 for 50 counts in 0.5 s, and
    # 50 in 1 s: ln 0.5 / sqrt(0.01 + 0.02) = -0.693147 / 0.173205 = -4.00189.
    assert w_statistic(50, 1.0, 100, 1.0, pseudo_count=0) == pytest.approx(-4.00189, abs=1e-4)


def test_w_statistic_handles_zero_counts_with_the_half_count():
    # N = 0 -> 0.5, N_prev = 100 -> 100.5: ln(0.5/100.5) / sqrt(1/100.5 + 1/0.5)
    # = -5.303305 / 1.417727 = -3.740709.
    assert w_statistic(0, 1.0, 100, 1.0) == pytest.approx(-3.740709, abs=1e-5)
    assert w_statistic(0, 1.0, 0, 1.0) == 0.0
    with pytest.raises(ValueError, match="positive counts"):
        w_statistic(0, 1.0, 100, 1.0, pseudo_count=0)  # the printed formula is undefined at N = 0


def test_thresholds_are_the_one_sided_normal_quantiles_of_the_paper():
    cfg = HAConfig()
    assert cfg.z_axial == pytest.approx(2.5758, abs=1e-4)  # 99.5 %
    assert cfg.z_radial == pytest.approx(3.0902, abs=1e-4)  # 99.9 %


def test_config_is_validated_like_any_scenario_section():
    cfg = parse(HAConfig, {"on_abort": "restart", "worse_to_back": 3})
    assert cfg.on_abort == "restart" and cfg.worse_to_back == 3
    with pytest.raises(ScenarioError, match="on_abort"):
        parse(HAConfig, {"on_abort": "retry"})
    with pytest.raises(ScenarioError, match="worse_to_back"):
        parse(HAConfig, {"worse_to_back": 4})
    with pytest.raises(ScenarioError, match=r"ha\.radial_min_gate_s=90.0: must be <= radial_gate_s = 60.0"):
        parse(HAConfig, {"radial_min_gate_s": 90}, "controllers.ha")


def test_a_measurement_runs_its_minimum_gate_then_counts_on_to_its_minimum_counts():
    ha = HeuristicController()
    gen = ha._count((1.0, 2.0, 3.0), 5.0, 1000, 1.0)
    assert next(gen) == Measure(1.0)  # the minimum time, a fixed gate
    assert gen.send(Reading(300, 1.0, (0, 0, 0))) == Measure(4.0, 700)  # the rest, up to the limit
    with pytest.raises(StopIteration) as stop:
        gen.send(Reading(700, 2.0, (0, 0, 0)))
    sample = stop.value.value
    assert (sample.counts, sample.elapsed_s, sample.xyz) == (1000, 3.0, (1.0, 2.0, 3.0))
    # Enough counts within the minimum gate: no second request.
    gen = ha._count((0.0, 0.0, 0.0), 5.0, 1000, 1.0)
    next(gen)
    with pytest.raises(StopIteration) as stop:
        gen.send(Reading(5000, 1.0, (0, 0, 0)))
    assert stop.value.value.counts == 5000


# --- initial positioning and verification ---------------------------------------------------
def test_blind_jump_to_z0_keeps_x_y_and_comes_first():
    bench, task = _setup(start_xy=(12.0, -5.0), start_dz=-900.0)
    log = _drive(HeuristicController(), bench, task, max_requests=2)
    first, second = log[0][0], log[1][0]
    assert isinstance(first, MoveTo) and first.z_um == pytest.approx(task.z0_um)
    assert cartesian(first.r_um, first.theta_rad) == pytest.approx((12.0, -5.0))
    assert isinstance(second, Measure) and second.integration_s <= 120.0


def test_no_signal_at_z0_aborts_after_one_verification():
    bench, task = _setup(start_xy=(300.0, 0.0))  # 10 mode radii off: background only
    ha = HeuristicController()
    res = run_trial(ha, bench, task, np.random.default_rng(3))
    assert ha.events[-1] == ("abort",) and ha.state.phase == "stopped"
    assert res.moves == 1 and res.measurements == 1 and not res.aligned
    assert res.measure_s == pytest.approx(120.0)  # background alone runs the whole gate
    verify = next(e for e in ha.events if e[0] == "verify")
    assert verify[1] is False


def test_verification_judges_against_the_tasks_background_estimate():
    # 50 um off: ~685 counts/s, ~86 of them signal: ~10,000 counts over 120 s against a
    # 3-sigma threshold of ~800, clear at the true background...
    bench, task = _setup(offset=(50.0, 0.0, 0.0), success_fraction=2.0)
    ha = HeuristicController()
    _drive(ha, bench, task, max_requests=3)
    assert ha.events[1][:2] == ("verify", True)
    # ...but not if the background were believed to be 30 % higher (~780/s: then it is all background).
    bench, task = _setup(offset=(50.0, 0.0, 0.0), success_fraction=2.0)
    task = dataclasses.replace(task, noise_rate_hz=1.3 * task.noise_rate_hz)
    _drive(ha, bench, task, max_requests=3)
    assert ha.events[1][:2] == ("verify", False) and ha.events[-1] == ("abort",)


def test_restart_on_abort_verifies_again_and_never_searches():
    bench, task = _setup(start_xy=(300.0, 0.0), time_limit_s=500.0)
    ha = HeuristicController(HAConfig(on_abort="restart"))
    res = run_trial(ha, bench, task, np.random.default_rng(3))
    kinds = [e[0] for e in ha.events]
    # Gates of 120 s: four are judged, the fifth outruns the 500 s and the driver stops the HA.
    assert kinds.count("verify") == 4 and kinds.count("restart") == 4 and res.measurements == 5
    assert not {"accept_axial", "accept_radial", "overshoot", "radial_shrink"} & set(kinds)
    assert not res.aligned and res.elapsed_s == pytest.approx(500.0)


def test_signal_at_z0_passes_verification_and_starts_the_axial_search():
    bench, task = _setup(offset=(40.0, 0.0, 0.0), success_fraction=2.0)  # weak, but well above background
    ha = HeuristicController()
    log = _drive(ha, bench, task, max_requests=4)
    assert ha.events[1][:2] == ("verify", True)
    third = log[2][0]
    assert isinstance(third, MoveTo) and abs(third.z_um - task.z0_um) == pytest.approx(HAConfig().axial_step_um)


# --- the axial search -----------------------------------------------------------------------
def test_axial_improvement_is_accepted_and_the_search_goes_on():
    # Laterally aligned, the optimum 1.5 mm further out: +400 um is clearly better.
    bench, task = _setup(offset=(0.0, 0.0, 1500.0), success_fraction=2.0)
    ha = HeuristicController(HAConfig(axial_step_um=400.0))
    _drive(ha, bench, task, until=lambda ev: sum(e[0] == "accept_axial" for e in ev) >= 2)
    accepted = [e[1] for e in ha.events if e[0] == "accept_axial"]
    assert accepted == pytest.approx([task.z0_um + 400.0, task.z0_um + 800.0])
    assert ha.state.good is not None and ha.state.good.z_um == pytest.approx(task.z0_um + 800.0)


def test_overshoot_reverses_and_shrinks_the_step_to_two_thirds():
    # At the axial optimum a 1.5 mm step loses ~40 % of the rate: clearly worse.
    bench, task = _setup(success_fraction=2.0)
    ha = HeuristicController(HAConfig(axial_step_um=1500.0))
    log = _drive(ha, bench, task, until=lambda ev: any(e[0] == "overshoot" for e in ev))
    assert ha.events[-1] == ("overshoot", pytest.approx(1000.0))
    assert ha.state.axial_dir == -1
    fresh_bench, fresh_task = _setup(success_fraction=2.0)
    log = _drive(HeuristicController(HAConfig(axial_step_um=1500.0)), fresh_bench, fresh_task, max_requests=8)
    z = [m.z_um - task.z0_um for m in _moves(log)]
    assert z[:3] == pytest.approx([0.0, 1500.0, -1000.0])  # jump, overshoot, back across Z0 at 2/3


def test_consecutive_worse_results_return_to_the_last_good_point():
    bench, task = _setup(success_fraction=2.0)
    ha = HeuristicController(HAConfig(axial_step_um=1500.0, worse_to_back=2))
    log = _drive(ha, bench, task, until=lambda ev: any(e[0] == "back_to_good" for e in ev))
    kinds = [e[0] for e in ha.events]
    assert kinds[:4] == ["jump", "verify", "overshoot", "back_to_good"]
    assert ha.events[3][1] == pytest.approx((0.0, 0.0, task.z0_um), abs=1e-9)
    z = [m.z_um - task.z0_um for m in _moves(log)]
    assert z == pytest.approx([0.0, 1500.0, -1000.0, 0.0])  # +1500 worse, -1000 worse, back to Z0


def test_three_worse_results_when_configured():
    bench, task = _setup(success_fraction=2.0)
    ha = HeuristicController(HAConfig(axial_step_um=1500.0, worse_to_back=3))
    log = _drive(ha, bench, task, until=lambda ev: any(e[0] == "back_to_good" for e in ev))
    z = [m.z_um - task.z0_um for m in _moves(log)]
    # +1500 worse, -1000 worse, +666.7 (worse or too close to tell), then back to Z0.
    assert z == pytest.approx([0.0, 1500.0, -1000.0, 2000.0 / 3.0, 0.0])
    assert [e[0] for e in ha.events][2:4] == ["overshoot", "overshoot"]


def test_an_axial_step_past_the_stages_travel_turns_back_unmeasured():
    # The stage ends 300 um beyond Z0: a 600 um step out would be clipped onto the good
    # point's neighbourhood and re-measure it; the HA turns and steps inwards instead.
    bench, task = _setup(success_fraction=2.0)
    bench.stage = dataclasses.replace(bench.stage, z_max_um=bench.z0_um + 300.0)
    task = dataclasses.replace(task, stage=bench.stage)
    ha = HeuristicController()
    log = _drive(ha, bench, task, max_requests=4)
    assert ha.events[2] == ("travel_limit", pytest.approx(task.z0_um))
    assert _moves(log)[1].z_um == pytest.approx(task.z0_um - HAConfig().axial_step_um)


# --- the radial search ----------------------------------------------------------------------
def test_radial_square_accepts_the_best_of_four_probes():
    bench, task = _setup(offset=(0.0, 20.0, 0.0), success_fraction=2.0)  # the optimum is +y
    ha = HeuristicController()
    log = _drive(ha, bench, task, until=lambda ev: any(e[0] == "accept_radial" for e in ev))
    event = next(e for e in ha.events if e[0] == "accept_radial")
    assert event[1:] == pytest.approx((0.0, HAConfig().radial_step_um), abs=1e-9)
    # The four probes before the move that starts the next square around the new point.
    square = [cartesian(m.r_um, m.theta_rad) for m in _moves(log)[-5:-1]]
    s = HAConfig().radial_step_um
    assert square == [pytest.approx(p, abs=1e-9) for p in [(s, 0), (0, s), (-s, 0), (0, -s)]]


def test_radial_square_shrinks_when_the_peak_is_inside_it():
    bench, task = _setup(success_fraction=2.0)  # at the optimum: every probe is worse
    ha = HeuristicController(HAConfig(radial_step_um=15.0))
    _drive(ha, bench, task, until=lambda ev: any(e[0] == "radial_shrink" for e in ev))
    assert ha.events[-1] == ("radial_shrink", pytest.approx(10.0))
    assert ha.state.good is not None and ha.state.good.xyz[:2] == pytest.approx((0.0, 0.0), abs=1e-9)


# --- count floors, time limits, worse vs inconclusive ----------------------------------------
def test_the_worse_floor_decides_between_overshoot_and_inconclusive_on_a_dim_source():
    # At the axial optimum a 1.5 mm step loses ~40 %: W ~ -16, clearly significant, but the
    # probe registers only ~29 counts/s, ~1700 counts by its 60 s limit.
    def first_axial(worse_min):
        bench, _ = _setup()
        bench = _dim(bench)
        ha = HeuristicController(HAConfig(axial_step_um=1500.0, axial_worse_min_counts=worse_min))
        log = _drive(ha, bench, _task(bench), until=lambda ev: len(ev) >= 3)
        return ha, log

    ha, log = first_axial(500)  # above the floor: a worse step, reversed and shrunk
    assert ha.events[2] == ("overshoot", pytest.approx(1000.0)) and ha.state.axial_dir == -1
    ha_high, log_high = first_axial(5000)  # below the floor: not "worse", only inconclusive
    assert ha_high.events[2][0::2] == ("inconclusive_axial", "counts")
    assert ha_high.state.axial_step_um == 1500.0 and ha_high.state.axial_dir == 1  # the step is kept
    # The time limit bound the probe: 31 s, then on to the 60 s limit without reaching 5000 counts.
    probe = [rep for req, rep, _ in log_high if isinstance(req, Measure)][1:3]
    assert sum(r.elapsed_s for r in probe) == pytest.approx(60.0) and sum(r.counts for r in probe) < 5000
    # The trajectories part: back across Z0 at 2/3 the step, or on to the radial square at Z0.
    z0 = ha.state.good.z_um
    nxt, nxt_high = _moves(log)[2], _moves(log_high)[2]
    assert nxt.z_um == pytest.approx(z0 - 1000.0)
    assert nxt_high.z_um == pytest.approx(z0) and nxt_high.r_um == pytest.approx(HAConfig().radial_step_um)


def test_the_better_floor_holds_back_an_improvement_on_a_dim_source():
    # The optimum 1.5 mm out: +400 um raises the rate by ~20 % (W ~ 6) on ~34 counts/s.
    def accepted(better_min):
        bench, _ = _setup(offset=(0.0, 0.0, 1500.0))
        bench = _dim(bench)
        ha = HeuristicController(HAConfig(axial_step_um=400.0, axial_better_min_counts=better_min))
        _drive(ha, bench, _task(bench), until=lambda ev: len(ev) >= 3)
        return ha.events[2]

    assert accepted(1500)[0] == "accept_axial"
    assert accepted(5000)[0::2] == ("inconclusive_axial", "counts")


def test_the_radial_count_floor_binds_within_the_time_limit_on_a_dim_source():
    # The optimum 20 um off in y: the +y probe is ~1.8x brighter than g (W ~ 20), on < 2500 counts in 60 s.
    def first_radial(min_counts):
        bench, _ = _setup(offset=(0.0, 20.0, 0.0))
        bench = _dim(bench)
        ha = HeuristicController(HAConfig(radial_min_counts=min_counts))
        _drive(ha, bench, _task(bench), max_requests=200, until=lambda ev: any(e[0] in ("accept_radial", "inconclusive_radial") for e in ev))
        return next(e for e in ha.events if e[0] in ("accept_radial", "inconclusive_radial"))

    assert first_radial(1000)[0] == "accept_radial"
    event = first_radial(5000)
    assert event[0] == "inconclusive_radial" and event[3] == "counts"


def test_an_inconclusive_axial_probe_gathers_counts_then_keeps_the_step():
    # The optimum 300 um out, the probe 600 um out: the same coupling on both sides, W ~ N(0, 1).
    bench, task = _setup(offset=(0.0, 0.0, 300.0), success_fraction=2.0)
    ha = HeuristicController()
    _drive(ha, bench, task, until=lambda ev: any(e[0] == "inconclusive_axial" for e in ev))
    kinds = [e[0] for e in ha.events]
    assert kinds[:4] == ["jump", "verify", "more_counts", "inconclusive_axial"]
    assert ha.events[2][3] == pytest.approx(HAConfig().axial_gate_s)  # counted on to the 60 s limit
    assert ha.events[3][2] == "w"
    assert ha.state.axial_step_um == HAConfig().axial_step_um and ha.state.axial_dir == 1  # no reversal, no shrink
    # ...and without the extra time (limit = minimum gate) it does not count on.
    ha2 = HeuristicController(HAConfig(axial_gate_s=31.0))
    bench2, task2 = _setup(offset=(0.0, 0.0, 300.0), success_fraction=2.0)
    _drive(ha2, bench2, task2, until=lambda ev: any(e[0] == "inconclusive_axial" for e in ev))
    assert [e[0] for e in ha2.events][:3] == ["jump", "verify", "inconclusive_axial"]


def test_counting_on_decides_what_a_short_gate_cannot_under_a_bright_background():
    # 300 um from the axial optimum the coupling is 2.5 % lower. On the leo bench that is W ~ -15
    # in one 31 s gate; under 10^6 counts/s of stray light the signal is 2 % of the rate and
    # E[W] = -2.3 at 31 s (decided 39 % of the time), -4.2 after counting on to 240 s (> 95 %).
    def first_verdicts(background, gate_s, seeds=range(20)):
        kinds = []
        for seed in seeds:
            bench, _ = _setup()
            if background:
                bench = _bright_background(bench)
            ha = HeuristicController(HAConfig(axial_step_um=300.0, axial_gate_s=gate_s))
            _drive(ha, bench, _task(bench), seed=seed, until=lambda ev: any(e[0] in ("overshoot", "inconclusive_axial", "accept_axial") for e in ev))
            kinds.append(next(e[0] for e in ha.events if e[0] in ("overshoot", "inconclusive_axial", "accept_axial")))
        return kinds

    assert first_verdicts(False, 31.0, range(5)) == ["overshoot"] * 5  # a dark bench decides at once
    short, long = first_verdicts(True, 31.0), first_verdicts(True, 240.0)
    # 20 trials each: 7.8 +- 2.2 expected decided with the short gate, >= 19 with the long one.
    assert short.count("overshoot") <= 12 and long.count("overshoot") >= 16, (short, long)
    assert "accept_axial" not in short + long  # a worse position is never taken for better


# --- repeated failure ------------------------------------------------------------------------
def test_repeated_failed_cycles_reinitialise_at_z0_with_the_initial_steps():
    # At the optimum with 50 um axial and 2 um radial steps no probe can be told apart from
    # the good point at 99.5 % / 99.9 %, so every cycle fails.
    bench, task = _setup(offset=(0.0, 0.0, 0.0), success_fraction=2.0)
    cfg = HAConfig(failed_cycles_to_reinit=2, axial_step_um=50.0, radial_step_um=2.0)
    ha = HeuristicController(cfg)
    log = _drive(ha, bench, task, max_requests=800, until=lambda ev: any(e[0] == "reinit" for e in ev) and len(ev) > 1 + _first(ev, "reinit"))
    assert [e for e in ha.events if e[0] == "cycle_failed"][:2] == [("cycle_failed", 1), ("cycle_failed", 2)]
    i = _first(ha.events, "reinit")
    assert ha.events[i - 1] == ("cycle_failed", 2)
    assert ha.state.reinits == 1
    # The first request after the re-initialisation goes to Z0 (at the good lateral point) and
    # counts there; the next axial probe is a full initial step away.
    after = [req for req, _, n in log if n > i]
    assert isinstance(after[0], MoveTo) and after[0].z_um == pytest.approx(task.z0_um)
    assert isinstance(after[1], Measure)
    assert isinstance(after[2], MoveTo) and abs(after[2].z_um - task.z0_um) == pytest.approx(cfg.axial_step_um)


def test_an_improving_cycle_resets_the_failure_count():
    # Cycles fail at the optimum; then the optimum drifts 1.5 mm out. The cycle after the
    # drift still fails (it judges against the good point's count from before the drift,
    # until back_to_good counts there afresh); a later one improves, and the failure after
    # that is counted from one again.
    bench, task = _setup(success_fraction=2.0)

    def drift(events, bench):
        if any(e[0] == "cycle_failed" for e in events):
            bench.optimum_offset_um = (0.0, 0.0, 1500.0)

    def improved_then_failed(events):
        kinds = [e[0] for e in events]
        return "accept_axial" in kinds and "cycle_failed" in kinds[kinds.index("accept_axial") :]

    ha = HeuristicController(HAConfig(failed_cycles_to_reinit=5))
    _drive(ha, bench, task, max_requests=1500, before=drift, until=improved_then_failed)
    failures = [e for e in ha.events if e[0] == "cycle_failed"]
    assert failures[:2] == [("cycle_failed", 1), ("cycle_failed", 2)]
    assert failures[-1] == ("cycle_failed", 1) and ha.state.reinits == 0


# --- end to end ------------------------------------------------------------------------------
def _trials(n, seed=11):
    rng = np.random.default_rng(seed)
    for k in range(n):
        r, th = 25.0 * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
        offset = (r * math.cos(th), r * math.sin(th), rng.uniform(-800.0, 800.0))
        sx, sy = cartesian(10.0 * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi))
        yield k, offset, (sx, sy), rng.uniform(-1000.0, 1000.0)


def test_moderate_misalignment_aligns_within_the_hour_in_most_trials():
    times: list[float] = []
    for k, offset, xy, dz in _trials(20):
        bench, task = _setup(offset=offset, start_xy=xy, start_dz=dz)
        res = run_trial(HeuristicController(), bench, task, np.random.default_rng(100 + k))
        times.append(res.time_to_align_s if res.aligned and res.time_to_align_s is not None else math.inf)
    aligned = np.isfinite(times)
    assert aligned.sum() >= 17, times
    assert max(t for t in times if math.isfinite(t)) <= 3600.0


def test_same_seed_gives_the_same_trace_and_branches():
    def once(seed):
        bench, task = _setup(offset=(15.0, -10.0, 600.0), start_xy=(5.0, 5.0), start_dz=300.0)
        ha = HeuristicController()
        res = run_trial(ha, bench, task, np.random.default_rng(seed), record_trace=True)
        return res.trace, list(ha.events)

    a, b, c = once(5), once(5), once(6)
    assert a == b
    assert a[0] != c[0]


def test_the_worse_floor_changes_the_benchmark_where_it_binds_and_only_there():
    from mission.experiment import run_benchmark

    def trials(scenario, worse_min):
        ha = HAConfig(axial_worse_min_counts=worse_min)
        sc = dataclasses.replace(scenario, controllers=dataclasses.replace(scenario.controllers, ha=ha))
        return run_benchmark(sc, ["ha"], 6, seed=4, progress=False)

    src = _SCENARIO.source
    dim = dataclasses.replace(
        _SCENARIO,
        source=dataclasses.replace(
            src,
            pump=dataclasses.replace(src.pump, power_mW=src.pump.power_mW / 500),
            detector=dataclasses.replace(src.detector, dark_count_rate_hz=5.0, background_rate_hz=0.0),
        ),
    )
    # leo: >= 18 500 counts in every 31 s gate, so a floor of 1 or 5000 cannot matter (the same trials).
    assert trials(_SCENARIO, 1).equals(trials(_SCENARIO, 5000))
    a, b = trials(dim, 1), trials(dim, 5000)
    assert not a.equals(b)
    assert (a.measurements != b.measurements).any()
