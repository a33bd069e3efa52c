"""The world's coupling (issue 22, item 2): tilt and lens aberration beyond every controller's Gaussian model."""

import dataclasses
import math

import numpy as np
import pytest

from mission.source.config import AberrationConfig, BenchConfig, SourceConfig, TiltConfig
from mission.source.coupling import AberrationTable, WorldCoupling, aberrated_overlap, mode_overlap, tilt_overlap
from mission.source.model import SourceModel

MODEL = SourceModel.from_config(SourceConfig(), BenchConfig())
W1, W2 = MODEL.coupling.waists_um
LAM = MODEL.coupling._lam_um


def _quadrature(d, x, y, tx, ty, n=601, half=200.0):
    """The overlap integral of a tilted, displaced Gaussian with the fibre mode, summed on a real-space grid."""
    k = 2 * np.pi / LAM
    z1, z2 = np.pi * W1**2 / LAM, np.pi * W2**2 / LAM
    a1, a2 = 1j * k / (2 * (d + 1j * z1)), 1j * k / (2 * (1j * z2))
    u = np.linspace(-half, half, n)
    xx, yy = np.meshgrid(u, u, indexing="ij")
    e1 = np.exp(-a1 * ((xx - x) ** 2 + (yy - y) ** 2) + 1j * k * (tx * (xx - x) + ty * (yy - y)))
    e2 = np.exp(-a2 * (xx**2 + yy**2))
    return abs(np.sum(e1 * np.conj(e2))) ** 2 / (np.sum(abs(e1) ** 2) * np.sum(abs(e2) ** 2))


@pytest.mark.parametrize("theta_mrad", [0.5, 2.0, 5.0])
def test_tilt_lowers_the_peak_as_marcuse(theta_mrad):
    """At the common waist, matched modes: eta = exp(-(pi w theta / lambda)^2) (Marcuse 1977, eq. 38)."""
    th = theta_mrad * 1e-3
    expected = math.exp(-((math.pi * W1 * th / LAM) ** 2))
    assert tilt_overlap(W1, W2, 0.0, 0.0, 0.0, th, 0.0, LAM) == pytest.approx(expected, abs=1e-12)
    # And the engine's scalar path, at the bench's optimum separation, gives the same loss.
    world = WorldCoupling(MODEL.coupling)
    assert world.efficiency_scalar(0.0, 0.0, MODEL.coupling.optimum_z_um, 0.0, th) == pytest.approx(expected, abs=1e-12)
    # The stage cannot undo it: the best translation of the fibre recovers nothing at matched waists.
    assert world.optimum(th, 0.0)[3] == pytest.approx(expected, abs=1e-7)


def test_tilt_overlap_unequal_waists_joyce_deloach():
    """Unequal waists at a common plane: [2 w1 w2 / (w1^2 + w2^2)]^2 exp(-2 pi^2 th^2 w1^2 w2^2 / (lam^2 (w1^2 + w2^2)))."""
    w1, w2, th = 18.0, 24.0, 3e-3
    expected = (2 * w1 * w2 / (w1**2 + w2**2)) ** 2 * math.exp(-2 * math.pi**2 * th**2 * w1**2 * w2**2 / (LAM**2 * (w1**2 + w2**2)))
    assert tilt_overlap(w1, w2, 0.0, 0.0, 0.0, th, 0.0, LAM) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("args", [(800.0, 5.0, -3.0, 2e-3, 1e-3), (-1500.0, 10.0, 0.0, 0.0, 4e-3), (300.0, -20.0, 8.0, -3e-3, 0.0)])
def test_tilt_overlap_matches_direct_quadrature(args):
    """The closed form against the overlap integral summed numerically in real space (independent of the algebra)."""
    d, x, y, tx, ty = args
    assert tilt_overlap(W1, W2, d, x, y, tx, ty, LAM) == pytest.approx(_quadrature(*args), abs=1e-9)
    world = WorldCoupling(MODEL.coupling)
    z = MODEL.coupling.optimum_z_um + d
    assert world.efficiency_scalar(x, y, z, tx, ty) == pytest.approx(_quadrature(*args), abs=1e-9)


def test_zero_aberration_reproduces_the_analytic_overlap():
    """The numerical k-space overlap with no aberration equals mode_overlap to 1e-6 (in fact ~1e-15)."""
    xs, ds = np.array([-40.0, -7.0, 0.0, 12.0, 35.0]), np.array([-4000.0, -900.0, 0.0, 450.0, 2500.0])
    num = aberrated_overlap(W1, W2, ds, xs, xs, LAM)
    ana = mode_overlap(W1, W2, ds[:, None, None], np.hypot(xs[None, :, None], xs[None, None, :]), LAM)
    assert np.max(np.abs(num - ana)) < 1e-6
    # With no aberration and no tilt the world's bench is the Gaussian one, to the bit.
    world = WorldCoupling(MODEL.coupling)
    for x, y, z in [(3.0, -2.0, 1700.0), (0.0, 0.0, 1580.0), (25.0, 10.0, 900.0)]:
        assert world.efficiency_scalar(x, y, z) == MODEL.coupling.efficiency_scalar(x, y, z)


def test_aberration_lowers_and_moves_the_peak_and_the_table_follows_the_numerics():
    """Spherical aberration: a lower peak (Strehl-like loss), a focus shifted along z; the table interpolates the numerics."""
    world = WorldCoupling(MODEL.coupling, spherical_waves=0.05, astigmatism_waves=0.03)
    x, y, z, eta = world.nominal_optimum
    assert eta < 0.99  # lower than the Gaussian's 1.0
    assert abs(z - MODEL.coupling.optimum_z_um) > 100.0  # the focus moved (by ~500 um at 0.05 waves)
    assert abs(x) < 0.1 and abs(y) < 0.1  # both terms are symmetric: no lateral shift
    d0 = MODEL.coupling._scalar_constants[3]
    for px, py, pz in [(3.0, -2.0, z), (10.0, 4.0, z + 300.0), (-15.0, 0.0, z - 800.0)]:
        direct = float(aberrated_overlap(W1, W2, pz - d0, np.array([px]), np.array([py]), LAM, 0.05, 0.03)[0, 0])
        assert world.efficiency_scalar(px, py, pz) == pytest.approx(direct, abs=2e-3)  # trilinear on 2.5 um x 125 um


def test_astigmatism_breaks_the_rotational_symmetry():
    table = AberrationTable.build(W1, W2, LAM, 0.0, 0.1)
    world = WorldCoupling(MODEL.coupling, 0.0, 0.1)
    assert table.values  # built
    z = MODEL.coupling.optimum_z_um + 600.0
    assert abs(world.efficiency_scalar(15.0, 0.0, z) - world.efficiency_scalar(0.0, 15.0, z)) > 1e-3


def test_world_bench_is_the_scenario_bench_and_the_gaussian_one_without_mismatch():
    bench_cfg = dataclasses.replace(BenchConfig(), tilt=TiltConfig(static_mrad=(3.0, 0.0)), aberration=AberrationConfig(spherical_waves=0.05))
    model = SourceModel.from_config(SourceConfig(), bench_cfg)
    ideal = model.bench(28.4)
    world = model.bench(28.4, world=True)
    assert ideal.world is None and world.world is not None
    assert world.max_rate_hz < ideal.max_rate_hz  # tilt and aberration lower the true peak
    assert world.efficiency() == pytest.approx(world.peak_efficiency(), abs=2e-3)  # aligned on the ground
    plain = SourceModel.from_config(SourceConfig(), BenchConfig())
    assert plain.bench(28.4, world=True).world is None  # no mismatch: the same bench as the paper's


def test_the_tilt_and_focus_laws_the_engine_flies():
    # mismatch_strong's bench (its YAML): 3 / 1.5 mrad static, -150 / -100 urad/K bending about the
    # 20 C reference, a 20 mm lever arm for knocks (a y displacement turns the fibre about x), and a
    # 1 um/K focus shift; the payload's state is what the engine steps.
    from mission.engine.payload import Payload
    from mission.scenario import load_scenario

    sc = load_scenario("scenarios/mismatch_strong.yaml")
    model = SourceModel.from_config(sc.source, sc.bench)
    payload = Payload(model, sc.thermal.bench, 28.4, 28.4)
    ref = sc.thermal.bench.reference_C
    for bench_C, (mx, my, mz) in [(20.0, (0.0, 0.0, 0.0)), (9.5, (12.0, -4.0, 300.0)), (31.0, (-3.0, 7.0, 0.0))]:
        d = bench_C - ref
        tx, ty = payload.tilt_rad(bench_C, (mx, my, mz))
        assert tx == pytest.approx(3e-3 - 150e-6 * d + my / 20e3, abs=1e-12)
        assert ty == pytest.approx(1.5e-3 - 100e-6 * d + mx / 20e3, abs=1e-12)
        assert model.focus_shift_um(bench_C, ref) == pytest.approx(1.0 * d, abs=1e-12)
    plain = SourceModel.from_config(SourceConfig(), BenchConfig())
    assert plain.tilt_rad(9.5, 20.0, (5.0, 5.0, 0.0)) == (0.0, 0.0) and plain.focus_shift_um(9.5, 20.0) == 0.0


def test_a_lever_arm_shorter_than_any_mount_is_refused_in_one_line():
    """Issue 24's hostile pass: ``knock_lever_arm_mm=1e-320`` passed validation, then a knock's d / arm
    overflowed to inf and the mission died in numpy (``lam < 0 or lam is NaN``). The law is the small-angle
    tilt d / arm; below 1 mm (a fibre ferrule is 2.5 mm across) it is no mount, so the schema stops there."""
    from mission.errors import MissionError
    from mission.scenario import load_scenario

    base = load_scenario("scenarios/mismatch_strong.yaml")
    for arm in (1e-320, 0.5):
        with pytest.raises(MissionError, match=r"bench\.tilt\.knock_lever_arm_mm") as err:
            base.replace(**{"bench.tilt.knock_lever_arm_mm": arm})
        assert "\n" not in str(err.value) and ">= 1" in str(err.value)
    assert base.replace(**{"bench.tilt.knock_lever_arm_mm": 1.0}).bench.tilt.knock_lever_arm_mm == 1.0
