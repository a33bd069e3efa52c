"""sac_mission: a translation-invariant state, the HA fallback and its record, a torch-free policy file."""

import dataclasses
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from mission.controllers.base import Measure, MoveTo, Reading
from mission.controllers.config import SACConfig, SACMissionConfig
from mission.controllers.drive import run_trial
from mission.controllers.mission_mdp import MISSION_MDP_KEYS, MissionObservation, observation_size
from mission.controllers.sac import Policy, SACController
from mission.controllers.sac_mission import SACMissionController, check_mission_policy
from mission.errors import ModelFileError
from mission.scenario import load_scenario
from mission.source.bench import cartesian, cylindrical
from mission.source.model import SourceModel

from .benches import make_bench, make_task

LEO = load_scenario("scenarios/leo.yaml")
SOURCE = SourceModel.from_config(LEO.source, LEO.bench)


def _policy(obs, rng=None, scale=0.3, hidden=16, meta=None):
    """A random (or, with ``rng=None``, all-zero: it never moves) actor of the right shape."""
    draw = (lambda *s: scale * rng.normal(size=s)) if rng is not None else (lambda *s: np.zeros(s))
    state = {
        "latent_pi.0.weight": draw(hidden, obs),
        "latent_pi.0.bias": draw(hidden),
        "latent_pi.2.weight": draw(hidden, hidden),
        "latent_pi.2.bias": draw(hidden),
        "mu.weight": draw(3, hidden),
        "mu.bias": draw(3),
    }
    return Policy.from_state_dict(state, meta or {})


def _steps(controller, bench, n, seed=5):
    """Drive ``controller`` for ``n`` moves on ``bench``; return each move's Cartesian displacement [um]."""
    gen = controller.run(make_task(bench), np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    reply = None
    moves: list[tuple[float, float, float]] = []
    while len(moves) < n:
        req = gen.send(reply)
        if isinstance(req, MoveTo):
            x0, y0 = cartesian(*bench.position[:2])
            z0 = bench.position[2]
            bench.move_to(req.r_um, req.theta_rad, req.z_um)
            x1, y1 = cartesian(*bench.position[:2])
            moves.append((x1 - x0, y1 - y0, bench.position[2] - z0))
            reply = bench.position
        else:
            assert isinstance(req, Measure)
            counts, dt = bench.measure(rng, req.integration_s, req.min_counts)
            reply = Reading(int(counts), float(dt), bench.position)
    gen.close()
    return np.array(moves)


# A problem and the same problem translated: start and optimum both moved by SHIFT (inside the stage).
START, OPTIMUM, SHIFT = (30.0, 0.7, 2600.0), (8.0, -6.0, 900.0), (25.0, -18.0, 420.0)


def _translated(shift):
    x, y = cartesian(START[0], START[1])
    r, th = cylindrical(x + shift[0], y + shift[1])
    start = (r, th, START[2] + shift[2])
    offset = tuple(o + s for o, s in zip(OPTIMUM, shift, strict=True))
    return make_bench(SOURCE, offset=offset, start=start)


def test_state_is_invariant_to_a_common_shift_of_start_and_optimum():
    # Without the travel-limit features (these runs come within a step of the far axial end, where the
    # features must differ; far from every limit they read 1: test_observation_sees_the_travel_limits_only_near_them).
    cfg = SACMissionConfig(travel_limits=False)
    ctrl = SACMissionController(_policy(observation_size(cfg), np.random.default_rng(3)), cfg)
    a = _steps(ctrl, _translated((0.0, 0.0, 0.0)), 8)
    b = _steps(ctrl, _translated(SHIFT), 8)
    assert np.abs(a).max() > 1.0  # the policy does move
    # Same readings (same noise stream, same expected rates) and the same actions, to rounding [um].
    assert np.allclose(a, b, atol=1e-6)


def test_the_papers_state_is_not_invariant():
    """The control experiment: the paper's absolute state acts differently on the translated problem."""
    cfg = SACConfig()
    ctrl = SACController(_policy(4 * cfg.observations, np.random.default_rng(3)), cfg)
    a = _steps(ctrl, _translated((0.0, 0.0, 0.0)), 8)
    b = _steps(ctrl, _translated(SHIFT), 8)
    assert not np.allclose(a, b, atol=1e-3)


def test_observation_has_no_absolute_position():
    cfg = SACMissionConfig(travel_limits=False)
    obs = MissionObservation(cfg, max_rate_hz=1.0e4, noise_rate_hz=600.0)
    s = obs.reset((100.0, 1.0, 3000.0), 5000.0)
    assert s.shape == (observation_size(cfg),) and np.all(s[[0, 1, 2]] == 0)  # at the best point
    s = obs.push((100.0, 1.0, 3500.0), 2000.0)
    assert s[-6] == pytest.approx(500.0 / cfg.z_scale_um)  # the last reading is 500 um above the best


def test_observation_sees_the_travel_limits_only_near_them():
    """The three limit features: distances to the lateral edge and both axial ends, in full steps, clipped to 1."""
    cfg = SACMissionConfig()
    stage = SOURCE.stage
    obs = MissionObservation(cfg, max_rate_hz=1.0e4, noise_rate_hz=600.0, stage=stage)
    assert observation_size(cfg) == observation_size(SACMissionConfig(travel_limits=False)) + 3
    # Far from every limit: all three read 1, whatever the position (the state stays translation-invariant).
    far_a = obs.reset((10.0, 0.3, 2000.0), 5000.0)[-3:]
    far_b = obs.reset((120.0, -2.0, 2600.0), 5000.0)[-3:]
    assert np.all(far_a == 1.0) and np.all(far_b == 1.0)
    # 100 um below the far end: (z_max - z) / z_step_max; 10 um inside the lateral edge: 10 / xy_step_max.
    s = obs.push((stage.r_max_um - 10.0, 0.0, stage.z_max_um - 100.0), 3000.0)[-3:]
    assert s == pytest.approx([10.0 / cfg.xy_step_max_um, 1.0, 100.0 / cfg.z_step_max_um])
    s = obs.push((0.0, 0.0, stage.z_min_um), 3000.0)[-3:]  # at the near end
    assert s == pytest.approx([1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="travel limits"):
        MissionObservation(cfg, 1.0e4, 600.0)  # the features need the stage
    # The log feature: 0 at the floor, 1 at c_max over the noise.
    assert obs.log_level(600.0) == pytest.approx(0.0, abs=1e-12) and obs.log_level(1.0e4 + 600.0) == pytest.approx(1.0)


def test_fallback_hands_the_window_to_the_ha_and_says_so():
    cfg = SACMissionConfig(stall_steps=6, on_stall="ha")
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)  # never moves: no progress
    bench = make_bench(SOURCE, offset=(0.0, 0.0, 0.0), start=(3.0, 0.0, SOURCE.coupling.optimum_z_um + 1200.0))
    res = run_trial(ctrl, bench, make_task(bench, success_min_counts=10_000), np.random.default_rng(1))
    assert ctrl.fallback and ctrl.fallback_step == 6
    assert res.extra == {"fallback": True, "fallback_step": 6, "fallback_reason": "stall"}
    assert ctrl.ha.events[0][0] == "jump"  # the HA took over: its blind jump to Z0 ...
    assert res.aligned  # ... and, 3 um off axis with the optimum at Z0, it aligns


def test_no_fallback_while_the_policy_makes_progress():
    cfg = SACMissionConfig(stall_steps=6)
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    bench = make_bench(SOURCE, start=(0.0, 0.0, SOURCE.coupling.optimum_z_um))  # at the optimum: aligned at once
    res = run_trial(ctrl, bench, make_task(bench), np.random.default_rng(1))
    assert res.aligned and res.extra == {"fallback": False, "fallback_step": None, "fallback_reason": None}


def _model_readings(ctrl, bench, task, seed=1):
    """Run ``ctrl`` on ``bench``; return the result and the readings its model fallback was handed."""
    handed = []
    run = ctrl.model.run

    def spy(task, rng, history=()):
        handed.extend(history)
        return run(task, rng, history=history)

    ctrl.model.run = spy
    return run_trial(ctrl, bench, task, np.random.default_rng(seed)), handed


def test_near_the_peak_the_model_finishes_with_the_policys_readings():
    # The policy is trained to the benchmark's 90 %; the mission asks for 95 %. A still policy 8 um off axis
    # (coupling ~0.87, over peak_fraction = 0.85) stops progressing at once: after peak_stall_steps = 3 steps the
    # model takes over, with the policy's 4 readings in its likelihood, and aligns.
    cfg = SACMissionConfig(on_stall="model")
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    bench = make_bench(SOURCE, start=(8.0, 0.0, SOURCE.coupling.optimum_z_um))
    assert 0.85 < bench.efficiency() < 0.9
    res, handed = _model_readings(ctrl, bench, make_task(bench, success_fraction=0.95, success_min_counts=10_000))
    assert res.extra == {"fallback": True, "fallback_step": 3, "fallback_reason": "peak"}
    assert len(handed) == 4 and all(r.counts >= cfg.step_min_counts for r in handed)
    assert res.aligned and res.final_efficiency > 0.95


def test_far_off_the_model_takes_over_after_the_stall_budget():
    cfg = SACMissionConfig(on_stall="model", stall_steps=5)
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    bench = make_bench(SOURCE, start=(45.0, 0.0, SOURCE.coupling.optimum_z_um + 600.0))  # ~no signal
    assert bench.efficiency() < 0.05
    res, handed = _model_readings(ctrl, bench, make_task(bench, success_min_counts=10_000))
    assert res.extra == {"fallback": True, "fallback_step": 5, "fallback_reason": "stall"} and len(handed) == 6
    assert res.aligned


def test_near_the_peak_the_ha_is_not_called():
    # The HA starts with a blind jump to Z0, which near the peak loses what the policy found: with
    # on_stall: ha only the stall budget hands over.
    cfg = SACMissionConfig(on_stall="ha", stall_steps=6)
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    bench = make_bench(SOURCE, start=(8.0, 0.0, SOURCE.coupling.optimum_z_um))
    res = run_trial(ctrl, bench, make_task(bench, success_fraction=0.95, success_min_counts=10_000), np.random.default_rng(1))
    assert res.extra["fallback_step"] == 6 and res.extra["fallback_reason"] == "stall"


def test_a_step_counts_until_step_min_counts():
    # Near the peak (~2e4 /s) 30 000 counts take ~1.6 s, not t_step_s = 5 s; far off the gate is t_step_s.
    cfg = SACMissionConfig()
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    gen = ctrl.run(make_task(make_bench(SOURCE)), np.random.default_rng(0))
    first = next(gen)
    assert first == Measure(cfg.t_step_s, cfg.step_min_counts)
    near = make_bench(SOURCE, start=(3.0, 0.0, SOURCE.coupling.optimum_z_um))
    counts, dt = near.measure(np.random.default_rng(0), first.integration_s, first.min_counts)
    n = cfg.step_min_counts
    assert counts == n and dt == pytest.approx(n / near.expected_rate_hz(), rel=0.05) and dt < cfg.t_step_s


def test_stop_on_stall_gives_the_window_back():
    cfg = SACMissionConfig(stall_steps=4, on_stall="stop")
    ctrl = SACMissionController(_policy(observation_size(cfg)), cfg)
    bench = make_bench(SOURCE, start=(60.0, 0.0, SOURCE.coupling.optimum_z_um))  # far off: no progress
    res = run_trial(ctrl, bench, make_task(bench), np.random.default_rng(1))
    assert not res.aligned and res.extra["fallback"]
    # One first count, then 4 steps of (move + count): the battery pays for 5 counts, not an hour.
    assert res.measurements == 5 and res.elapsed_s < 5 * cfg.t_step_s + 10.0 and res.extra["fallback_reason"] == "stall"


def test_fallback_is_in_the_mission_records(tmp_path):
    from mission.engine import orbit_for, run_mission

    cfg = SACMissionConfig(stall_steps=3)
    meta = {"agent": "sac_mission", "mdp": {k: getattr(cfg, k) for k in MISSION_MDP_KEYS}}
    path = _policy(observation_size(cfg), meta=meta).save(tmp_path / "still.safetensors")
    smoke = load_scenario("scenarios/smoke.yaml")
    ctrls = dataclasses.replace(smoke.controllers, sac_mission=dataclasses.replace(cfg, model_path=str(path)))
    smoke = dataclasses.replace(smoke, controllers=ctrls)
    res = run_mission(smoke, "sac_mission", seed=11, orbits=3, orbit=orbit_for(smoke, 3))
    assert res.recalibrations, "the smoke mission asks for at least one recalibration"
    # A still policy never progresses: every recalibration not aligned by its first reading fell back at step 3.
    for r in res.recalibrations:
        assert r["fallback"] == (r["measurements"] > 1) and r["fallback_step"] == (3 if r["fallback"] else None)
    assert sum(r["fallback"] for r in res.recalibrations) >= 1
    # The summary says how often (the report's "handed on" row); controllers without a hand-over have none.
    share = sum(r["fallback"] for r in res.recalibrations) / len(res.recalibrations)
    assert res.summary["handed_on_fraction"] == pytest.approx(share)
    assert np.isnan(run_mission(smoke, "ha", seed=11, orbits=3, orbit=orbit_for(smoke, 3)).summary["handed_on_fraction"])


def test_a_paper_policy_is_refused(tmp_path):
    cfg = SACMissionConfig()
    with pytest.raises(ModelFileError, match=r"is not a sac_mission policy"):
        check_mission_policy(_policy(observation_size(cfg), meta={}), cfg, tmp_path / "p.safetensors")
    meta = {"agent": "sac_mission", "mdp": {"t_step_s": 10.0}}
    with pytest.raises(ModelFileError, match=rf"trained with t_step_s=10.0, the scenario has controllers.sac_mission.t_step_s={cfg.t_step_s}"):
        check_mission_policy(_policy(observation_size(cfg), meta=meta), cfg, tmp_path / "p.safetensors")


def test_shipped_policy_loads_without_torch():
    code = (
        "import sys, numpy as np\n"
        "from mission.scenario import load_scenario\n"
        "from mission.controllers.registry import make_controller\n"
        "c = make_controller('sac_mission', load_scenario('scenarios/leo.yaml'))\n"
        "a = c.policy.act(np.zeros(c.policy.obs_size))\n"
        "assert a.shape == (3,) and np.all(np.abs(a) <= 1)\n"
        "bad = sorted(m for m in ('torch', 'stable_baselines3', 'gymnasium', 'jax') if m in sys.modules)\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_shipped_policy_records_its_training():
    from mission.controllers.sac import SHIPPED_POLICIES

    meta = json.loads((SHIPPED_POLICIES / "sac_mission_leo.safetensors.json").read_text())
    assert meta["agent"] == "sac_mission" and meta["steps"] <= 500_000  # issue 10: within 500 k steps
    # issue 22: a command that runs as written (benchmarks/policy_reproduce.py runs it), as the trainer was invoked
    assert re.match(r"(python -m )?mission train scenarios/leo\.yaml --agent sac_mission ", meta["command"])
    assert meta["mdp"]["travel_limits"] is True and meta["observation_size"] == observation_size(LEO.controllers.sac_mission)
    assert (SHIPPED_POLICIES / "sac_mission_leo.train.csv").is_file()


def _limit_cases(kind: str, n: int):
    """An optimum within one step of a travel limit and the fibre knocked from it (15 um per lateral axis, 400 um
    axially, towards or away from the limit): ``n`` (offset, start) pairs."""
    st, z0 = SOURCE.stage, SOURCE.coupling.optimum_z_um
    rng = np.random.default_rng(11)
    out = []
    for i in range(n):
        kx, ky = rng.normal(0.0, 15.0, 2)
        dz = 400.0 if i % 2 == 0 else -400.0
        if kind == "z_max":  # Z0 600 um below the far end stop (issue 22's trapped case)
            zopt = st.z_max_um - 600.0
            r, th = cylindrical(kx, ky)
            out.append(((0.0, 0.0, zopt - z0), (r, th, zopt + dz)))
        elif kind == "z_min":
            zopt = st.z_min_um + 300.0
            r, th = cylindrical(kx, ky)
            out.append(((0.0, 0.0, zopt - z0), (r, th, zopt + dz)))
        else:  # the optimum 20 um inside the lateral edge
            r, th = cylindrical(st.r_max_um - 20.0 + kx, ky)
            out.append(((st.r_max_um - 20.0, 0.0, 0.0), (r, th, z0 + dz / 2)))
    return out


@pytest.mark.parametrize("kind", ["z_max", "z_min", "lateral"])
def test_the_shipped_policy_is_not_trapped_at_a_travel_limit(kind):
    """The policy alone (``on_stall: stop``, no fallback) with the optimum just inside an end stop, knocked as a mission
    recalibration starts: it never spends most of an attempt pressed against a stop (the previous policy, blind to
    its travel, drove into the far end and stayed there) and aligns to the benchmark's 90 % from most starts
    (measured: 6 and 6 of 6 by the axial ends, 4 of 6 by the lateral edge, where it is least trained)."""
    st = SOURCE.stage
    cfg = dataclasses.replace(LEO.controllers.sac_mission, on_stall="stop")
    ctrl = SACMissionController.from_config(cfg)
    aligned = 0
    for seed, (offset, start) in enumerate(_limit_cases(kind, 6)):
        bench = make_bench(SOURCE, offset=offset, start=start)
        res = run_trial(ctrl, bench, make_task(bench, time_limit_s=900.0), np.random.default_rng(seed), record_trace=True)
        aligned += res.aligned
        at_stop = sum(r >= st.r_max_um - 1.0 or z >= st.z_max_um - 1.0 or z <= st.z_min_um + 1.0 for _, r, _, z, _ in res.trace)
        assert at_stop <= len(res.trace) // 2, f"{kind}, start {seed}: {at_stop} of {len(res.trace)} readings at a stop"
    assert aligned >= 4, f"{kind}: aligned from {aligned} of 6 starts"
