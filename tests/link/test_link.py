"""The downlink against analytic limits: far-field diffraction (Friis), clipping, pointing, air mass, sky."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mission.link.atmosphere import air_mass, rayleigh_optical_depth, slant_transmittance, zenith_transmittance
from mission.link.background import background_rate_hz, default_sky_radiance, sky_radiance
from mission.link.beam import beam_radius_m, clipping_transmission, collected_fraction, optimal_waist_m, rayleigh_range_m
from mission.link.config import LinkConfig, StationLinkConfig
from mission.link.downlink import downlink_arm, loss_dB

LAM = 1550e-9
W0 = optimal_waist_m(0.3)
HUNDREDTH_DB = 0.01


def test_beam_radius_is_sqrt2_waist_at_the_rayleigh_range():
    # Siegman eq. 17.5-13: w(z_R) = sqrt(2) w0, exactly.
    assert beam_radius_m(rayleigh_range_m(W0, LAM), W0, LAM) == pytest.approx(np.sqrt(2) * W0, rel=1e-12)


@pytest.mark.parametrize("range_km", [1000.0, 2000.0])
def test_diffraction_loss_matches_the_far_field_friis_formula(range_km):
    # Friis transmission with the Gaussian transmit gain 8 pi^2 w0^2 / lambda^2 and the receiver gain
    # (pi D_R / lambda)^2: eta = pi^2 w0^2 D_R^2 / (2 lambda^2 L^2). The exact 1 - exp(-2 a^2 / w^2) is
    # below it by ~x/2 for x = 2 a^2 / w^2 (~1.8 % at 1000 km, 0.5 % at 2000 km for a 1 m telescope).
    L, d_r = range_km * 1e3, 1.0
    friis = np.pi**2 * W0**2 * d_r**2 / (2 * LAM**2 * L**2)
    exact = float(collected_fraction(L, W0, LAM, d_r))
    x = 2 * (d_r / 2) ** 2 / float(beam_radius_m(L, W0, LAM)) ** 2
    assert float(loss_dB(exact)) == pytest.approx(float(loss_dB(friis)) - 10 * np.log10(1 - x / 2), abs=HUNDREDTH_DB)
    assert abs(float(loss_dB(exact) - loss_dB(friis))) < (0.09 if range_km == 1000 else 0.025)


def test_klein_degnan_waist_clips_eight_percent():
    # a / w0 = 1.12: 1 - exp(-2 x 1.12^2) = 0.9187 (Klein & Degnan 1974: the optimum truncation passes 91.9 %).
    assert clipping_transmission(0.3, W0) == pytest.approx(1 - np.exp(-2 * 1.12**2), rel=1e-12)
    assert clipping_transmission(0.3, W0) == pytest.approx(0.9187, abs=1e-4)


def test_pointing_jitter_of_half_the_beam_radius_costs_three_dB():
    # Mean intensity of a jittered Gaussian: peak x w^2 / (w^2 + 4 sigma^2 L^2); sigma L = w / 2 halves it.
    L = 1.2e6
    w = float(beam_radius_m(L, W0, LAM))
    sigma = 0.5 * w / L
    ratio = float(collected_fraction(L, W0, LAM, 0.01, sigma) / collected_fraction(L, W0, LAM, 0.01))
    assert 10 * np.log10(ratio) == pytest.approx(-3.0103, abs=1e-3)
    # A bias of one beam radius: exp(-2) of the on-axis share.
    biased = float(collected_fraction(L, W0, LAM, 0.01, 0.0, w / L) / collected_fraction(L, W0, LAM, 0.01))
    assert biased == pytest.approx(np.exp(-2.0), rel=1e-9)


def test_atmosphere_at_zenith_and_30_degrees():
    # Kasten & Young (1989): X(90) = 0.9997, X(30) = 1.9943 (the plane-parallel 1/sin(30) = 2 to 0.3 %).
    assert float(air_mass(90.0)) == pytest.approx(0.99971, abs=1e-5)
    assert float(air_mass(30.0)) == pytest.approx(1.99429, abs=1e-5)
    t_z = 0.86
    assert float(slant_transmittance(90.0, t_z)) == pytest.approx(t_z, rel=1e-4)
    # at 30 deg the transmittance is the zenith's squared to 0.01 dB
    assert abs(float(loss_dB(slant_transmittance(30.0, t_z))) - float(loss_dB(t_z**2))) < HUNDREDTH_DB
    assert float(slant_transmittance(-1.0, t_z)) == 0.0


def test_rayleigh_optical_depth_and_zenith_defaults():
    # Sea-level Rayleigh optical depth at 550 nm: 0.0973 (Bodhaine et al., J. Atmos. Ocean. Tech. 16, 1854 (1999)).
    assert rayleigh_optical_depth(550.0) == pytest.approx(0.0973, abs=0.001)
    # thinner with height (pressure scale height), higher transmittance at longer wavelength
    assert zenith_transmittance(810.0, 3153.0) > zenith_transmittance(810.0, 0.0)
    assert zenith_transmittance(1550.0) > zenith_transmittance(810.0)
    assert 0.8 < zenith_transmittance(810.0) < 0.9  # clear sky at sea level, 810 nm (module notes: 0.86)


def test_sky_is_night_below_astronomical_twilight_and_day_above_the_horizon():
    night, day = default_sky_radiance(1550.0)
    assert day > 1e3 * night
    sun = np.array([-40.0, -18.0, -9.0, 0.0, 30.0])
    r = sky_radiance(sun, night, day, -18.0)
    assert r[0] == r[1] == night and r[3] == r[4] == pytest.approx(day)
    assert r[1] < r[2] < r[3]
    assert r[2] == pytest.approx(np.sqrt(night * day))  # half-way through twilight in the logarithm


def test_background_rate_is_the_radiometric_count():
    # L A Omega d_lambda eta / (h c / lambda) by hand: 1e-7 W/m2/sr/nm, 1 m, 100 urad, 1 nm, 0.5, 1550 nm.
    area, omega = np.pi * 0.25, np.pi * (50e-6) ** 2
    photon = 6.62607015e-34 * 299792458.0 / 1550e-9
    assert float(background_rate_hz(1e-7, 1.0, 100.0, 1.0, 0.5, 1550.0)) == pytest.approx(1e-7 * area * omega * 0.5 / photon, rel=1e-12)


def test_station_overrides_and_the_elevation_mask():
    link = LinkConfig(stations=(StationLinkConfig(name="big", aperture_m=2.0, zenith_transmittance=0.5),))
    assert link.receiver_for("big").aperture_m == 2.0 and link.receiver_for("other").aperture_m == 1.0
    rng, el, sun = np.array([3e6, 3e6]), np.array([40.0, 5.0]), np.array([-30.0, -30.0])
    big = downlink_arm(link, "big", 0.0, 1550.0, rng, el, sun, 10.0)
    small = downlink_arm(link, "other", 0.0, 1550.0, rng, el, sun, 10.0)
    assert big.efficiency[1] == 0.0  # below the mask
    # 4x the collecting area (small-aperture limit), a darker zenith: 0.5^X(40) against the default's
    x = float(air_mass(40.0))
    t_def = zenith_transmittance(1550.0, 0.0)
    expected = 4.0 * (0.5 / t_def) ** x
    assert big.efficiency[0] / small.efficiency[0] == pytest.approx(expected, rel=0.03)
    assert big.noise_hz[0] > small.noise_hz[0]  # more sky through the larger aperture


@settings(max_examples=200, deadline=None)
@given(st.floats(1e3, 1e8), st.floats(1e-3, 1.0), st.floats(400e-9, 2e-6), st.floats(1e-3, 10.0), st.floats(0.0, 1e-4), st.floats(0.0, 1e-4))
def test_collected_fraction_is_a_share(L, w0, lam, d_r, jitter, bias):
    eta = float(collected_fraction(L, w0, lam, d_r, jitter, bias))
    assert 0.0 <= eta <= 1.0
    assert eta <= float(collected_fraction(L, w0, lam, d_r)) + 1e-15  # pointing errors never help


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 90.0), st.floats(0.01, 1.0))
def test_slant_transmittance_is_a_share_and_falls_toward_the_horizon(el, t_z):
    t = float(slant_transmittance(el, t_z))
    assert 0.0 <= t <= 1.0
    assert t <= float(slant_transmittance(min(el + 5.0, 90.0), t_z)) + 1e-12


@pytest.mark.parametrize("night_deg", [0.0, -0.0])
def test_no_twilight_band_is_a_step_from_night_to_day(night_deg):
    """``link.night_sun_elevation_deg = 0`` (the schema's top end): twilight has no width, so the sky is
    night below the horizon and day from it; it was 0/0 there (NaN radiance with the Sun on the horizon)."""
    night, day = default_sky_radiance(1550.0)
    with np.errstate(all="raise"):
        r = sky_radiance(np.array([-5.0, -0.0, 0.0, 5.0]), night, day, night_deg)
    assert list(r) == [night, day, day, day]


def test_a_transmitter_narrower_than_a_millimetre_is_refused_in_one_line():
    """A 1e-320 m transmit aperture or waist passed validation and ended the mission in ZeroDivisionError
    (its Rayleigh range pi w^2 / lambda underflows). The Gaussian far-field law (Siegman, Lasers, ch. 17)
    needs w >> lambda; the schema starts at 1 mm, already a fibre collimator rather than a telescope."""
    from mission.errors import MissionError
    from mission.scenario import load_scenario

    base = load_scenario("scenarios/smoke.yaml")
    for path in ("link.transmitter.aperture_m", "link.transmitter.waist_m"):
        with pytest.raises(MissionError, match=path.replace(".", r"\.")) as err:
            base.replace(**{path: 1e-320})
        assert "\n" not in str(err.value) and ">= 0.001" in str(err.value)
