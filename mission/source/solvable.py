"""Whether the physics can be solved for a source design, checked before any work (issue 24).

Each value of the source's fields may lie inside its own range and yet leave the physics
without a solution: a poling period that phase-matches the pump at no temperature the model
covers (the degeneracy search, a ``brentq`` on [-100, 250] °C, has no sign change), a pump
whose degenerate wavelength lies below the crystal's spectral window, or a stage that cannot
reach the coupling optimum. :func:`check_source` asks the same questions the physics asks, with
the crystal's and the coupling's own public functions, and answers with a
:class:`~mission.errors.ScenarioError` naming the field and the fix. It costs a few
microseconds (numpy only): the scenario's validation runs it every time.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ScenarioError
from .config import BenchConfig, SourceConfig
from .coupling import FocusedMode
from .crystal import Crystal

__all__ = ["DEGENERACY_SEARCH_C", "check_source", "check_stage_reaches", "matching_period_um", "nominal_optimum_z_um", "lateral_radius_um"]

#: The temperatures the degeneracy search covers [°C] (``crystal._degeneracy_temperature_C``).
DEGENERACY_SEARCH_C = (-100.0, 250.0)


def _crystal(source: SourceConfig) -> Crystal:
    c = source.crystal
    return Crystal(
        length_m=c.length_mm * 1e-3,
        period_um=c.poling_period_um,
        period_ref_C=c.period_reference_C,
        alpha_per_K=c.expansion_alpha_per_K,
        beta_per_K2=c.expansion_beta_per_K2,
        pump_nm=source.pump.wavelength_nm,
        filter_fwhm_nm=c.filter_fwhm_nm,
    )


def matching_period_um(source: SourceConfig, temperature_C: float) -> float:
    """The poling period that phase-matches degenerate SPDC of the pump at ``temperature_C`` [um].

    Δk0 = k_p − 2 k(2 λ_p) − 2π/Λ(T) = 0 (first-order QPM, Boyd, *Nonlinear Optics*, 3rd ed.,
    Sec. 2.9), with Λ(T) = Λ0 (1 + α ΔT + β ΔT²): Λ0 = 2π / ((k_p − 2 k_s)(1 + α ΔT + β ΔT²)).
    """
    c = source.crystal
    crystal = Crystal(
        period_um=1.0,
        pump_nm=source.pump.wavelength_nm,
        period_ref_C=c.period_reference_C,
        alpha_per_K=c.expansion_alpha_per_K,
        beta_per_K2=c.expansion_beta_per_K2,
        window_signal_min_nm=1.0,
    )
    k = float(crystal.wavenumber_per_m(crystal.pump_nm, temperature_C) - 2 * crystal.wavenumber_per_m(crystal.degenerate_nm, temperature_C))
    return 2 * math.pi / k * 1e6 / float(crystal.poling_period_um(temperature_C))


def check_source(source: SourceConfig, path: str = "source") -> None:
    """Refuse a source design the crystal model cannot solve (one :class:`ScenarioError` naming the field).

    Raises:
        ScenarioError: the pump's degenerate wavelength lies below the spectral window, or no
            temperature in :data:`DEGENERACY_SEARCH_C` phase-matches the pump with this period.
    """
    window_nm = Crystal.window_signal_min_nm  # the class default: the model's fixed window edge
    pump = source.pump.wavelength_nm
    if not window_nm < 2 * pump:
        raise ScenarioError(
            f"{path}.pump.wavelength_nm",
            pump,
            f"its degenerate pairs ({2 * pump:g} nm) would lie below the crystal model's spectral window "
            f"(from {window_nm:g} nm); use a pump above {window_nm / 2:g} nm (paper: 775 nm)",
        )
    crystal = _crystal(source)
    lo, hi = DEGENERACY_SEARCH_C
    dk = np.asarray(crystal.delta_k_degenerate_per_m(np.array([lo, hi])), dtype=float)
    if not (np.all(np.isfinite(dk)) and dk[0] * dk[1] <= 0):
        ref = source.crystal.period_reference_C
        try:
            fix = f"for this pump a period near {matching_period_um(source, ref):.3f} um phase-matches at {ref:g} °C"
        except (ArithmeticError, ValueError):
            fix = "choose the period and pump together (paper: 19.388 um at 775 nm)"
        raise ScenarioError(
            f"{path}.crystal.poling_period_um",
            source.crystal.poling_period_um,
            f"phase-matches the {pump:g} nm pump at no temperature between {lo:g} and {hi:g} °C; {fix}",
        )


def nominal_optimum_z_um(bench: BenchConfig, wavelength_nm: float) -> float:
    """Z0, the lens separation where the two focusers' waists coincide [um] (:mod:`.coupling`).

    The coupling's optimum (``Coupling.optimum_z_um``, found numerically) is this point for the
    model's two Gaussian waists.
    """
    lam_um = wavelength_nm * 1e-3
    s = 0.0
    for f in (bench.input_fibre, bench.output_fibre):
        s += FocusedMode(f.mode_field_diameter_um, f.focal_length_um, f.fibre_to_lens_um).waist(lam_um)[1]
    return s


def lateral_radius_um(bench: BenchConfig, wavelength_nm: float) -> float:
    """The 1/e² lateral radius of the coupling at Z0 [um]: √(w1² + w2²) for two Gaussian waists.

    The overlap of two coaxial Gaussian modes offset laterally by d at their common waist plane is
    η(d) = η0 exp(−2 d² / (w1² + w2²)) (Joyce & DeLoach 1984), which falls to η0/e² at d = √(w1² + w2²).
    """
    lam_um = wavelength_nm * 1e-3
    w = [FocusedMode(f.mode_field_diameter_um, f.focal_length_um, f.fibre_to_lens_um).waist(lam_um)[0] for f in (bench.input_fibre, bench.output_fibre)]
    return math.hypot(*w)


def check_stage_reaches(
    bench: BenchConfig, wavelength_nm: float, lateral_um: float = 0.0, axial_um: float = 0.0, why: str = "", path: str = "bench.stage"
) -> None:
    """Refuse a stage whose travel cannot reach an optimum displaced by ``lateral_um`` and ``±axial_um`` from Z0.

    Raises:
        ScenarioError: naming ``r_max_um``, ``z_min_um`` or ``z_max_um`` and the travel needed.
    """
    st = bench.stage
    z0 = nominal_optimum_z_um(bench, wavelength_nm)
    because = f" ({why})" if why else ""
    if st.r_max_um < lateral_um:
        raise ScenarioError(
            f"{path}.r_max_um",
            st.r_max_um,
            f"the optimum may lie {lateral_um:g} um off axis{because}, out of the stage's reach; allow at least {lateral_um:g} um (default 500)",
        )
    if st.z_min_um > z0 - axial_um:
        raise ScenarioError(
            f"{path}.z_min_um",
            st.z_min_um,
            f"the optimum lens separation reaches down to "
            f"{z0 - axial_um:.0f} um (Z0 = {z0:.0f} um{', minus ' + format(axial_um, 'g') if axial_um else ''}"
            f"){because}; the stage must reach it: use at most {max(z0 - axial_um, 0):.0f} um",
        )
    if st.z_max_um < z0 + axial_um:
        raise ScenarioError(
            f"{path}.z_max_um",
            st.z_max_um,
            f"the optimum lens separation reaches up to "
            f"{z0 + axial_um:.0f} um (Z0 = {z0:.0f} um{', plus ' + format(axial_um, 'g') if axial_um else ''}"
            f"){because}; the stage must reach it: use at least {z0 + axial_um:.0f} um",
        )
