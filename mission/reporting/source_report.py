"""The source characterisation report: crystal and coupling tables, figures, headline numbers.

In the spirit of the paper's Supplementary Note 1 figures (wavelengths, opening angle and
mismatch vs T; spectral statistics and brightness vs T; the biphoton amplitude). The numbers
come from :mod:`mission.source`; this module only tabulates and draws them
(``python -m mission.source`` calls :func:`write_source_report`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from numpy.typing import ArrayLike  # noqa: E402

from ..source.crystal import Crystal  # noqa: E402
from ..source.model import SourceModel  # noqa: E402
from .files import save_figure, write_csv  # noqa: E402
from .provenance import write_provenance  # noqa: E402

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["TABLE_COLUMNS", "crystal_table", "plot_crystal", "coupling_table", "plot_coupling", "summary_lines", "headline_table", "write_source_report"]

TABLE_COLUMNS = (
    "temperature_C",
    "delta_k_per_m",
    "signal_nm",
    "idler_nm",
    "opening_angle_deg",
    "spectrum_mean_nm",
    "spectrum_mode_nm",
    "spectrum_std_nm",
    "spectrum_fwhm_nm",
    "brightness_rel",
)


def crystal_table(crystal: Crystal, temperatures_C: ArrayLike) -> pd.DataFrame:
    """Table of the crystal's phase-matching and spectral properties at each temperature.

    Args:
        crystal: the crystal model.
        temperatures_C: 1-D temperatures in degC.

    Returns:
        DataFrame with columns TABLE_COLUMNS, one row per temperature. delta_k_per_m is the
        degenerate collinear mismatch; signal_nm/idler_nm are NaN where no collinear
        solution exists (below T_deg); opening_angle_deg is 0 where they exist.
    """
    t = np.atleast_1d(np.asarray(temperatures_C, dtype=float))
    signal_nm, idler_nm = crystal.collinear_wavelengths_nm(t)
    stats = crystal.spectrum_stats(t)
    table = pd.DataFrame(
        {
            "temperature_C": t,
            "delta_k_per_m": crystal.delta_k_degenerate_per_m(t),
            "signal_nm": signal_nm,
            "idler_nm": idler_nm,
            "opening_angle_deg": crystal.opening_angle_deg(t),
            "spectrum_mean_nm": stats["mean_nm"],
            "spectrum_mode_nm": stats["mode_nm"],
            "spectrum_std_nm": stats["std_nm"],
            "spectrum_fwhm_nm": stats["fwhm_nm"],
            "brightness_rel": crystal.brightness_rel(t),
        }
    )
    return table[list(TABLE_COLUMNS)]


def _legend(ax: plt.Axes, below: bool = False) -> None:
    """The legend beside (or below) the axes, never over the curves."""
    if below:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=8, frameon=False, ncol=2)
    else:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _mark_t_deg(ax: plt.Axes, t_deg: float, label: bool = True) -> None:
    ax.axvline(t_deg, color="grey", ls="--", lw=1, label=f"$T_{{deg}}$ = {t_deg:.2f} °C" if label else None)


def _geometry(crystal: Crystal) -> str:
    if not crystal.focused:
        return "plane-wave collinear"
    xp, xs, xi = crystal.focusing_parameters()
    return f"focused, waists {crystal.pump_waist_um:g} / {crystal.signal_waist_um:g} / {crystal.idler_waist_um:g} µm (ξ = {xp:.2f} / {xs:.2f} / {xi:.2f})"


def _describe(crystal: Crystal) -> str:
    filt = "no filter" if crystal.filter_fwhm_nm is None else f"{crystal.filter_fwhm_nm:g} nm band-pass ({crystal.filter_counts})"
    return f"MgO:PPLN, L = {crystal.length_m * 1e3:g} mm, Λ = {crystal.period_um:g} µm, pump {crystal.pump_nm:g} nm, {_geometry(crystal)}, {filt}"


def _fibre_rates(model: SourceModel) -> tuple[float, float | None]:
    """Pairs per second into the fibres at peak brightness, and the geometry's share of the optimally
    focused rate (Boyd-Kleinman xi = 2.84; None in the plane-wave limit)."""
    cr = model.crystal
    rate = float(model.photon_rate_for_brightness(1.0))
    if not cr.focused:
        return rate, None
    return rate, cr.fibre_rate_scale() / cr.optimally_focused().fibre_rate_scale()


def plot_crystal(crystal: Crystal, table: pd.DataFrame, out_dir: str | Path) -> list[Path]:
    """Write the three characterisation figures as PNGs; return their paths.

    Figures: crystal_wavelengths_angle_dk.png (collinear wavelengths, opening angle,
    log10|Delta k|), crystal_spectrum_brightness.png (mean/mode, std/FWHM, relative
    brightness with peak and acceptance), crystal_biphoton.png (biphoton amplitude at 25 degC
    and at the peak-brightness temperature).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = table["temperature_C"].to_numpy()
    t_deg = crystal.degeneracy_temperature_C()
    t_peak = crystal.peak_brightness_temperature_C()
    paths = [
        _plot_wavelengths_angle_dk(crystal, table, t, t_deg, out),
        _plot_spectrum_brightness(crystal, table, t, t_deg, t_peak, out),
        _plot_biphoton(crystal, t_peak, out),
    ]
    return paths


def _plot_wavelengths_angle_dk(crystal: Crystal, table: pd.DataFrame, t: np.ndarray, t_deg: float, out: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    ax = axes[0]
    ax.plot(t, table["signal_nm"], color="tab:blue", label="signal (collinear)")
    ax.plot(t, table["idler_nm"], color="tab:red", label="idler (collinear)")
    ax.axhline(crystal.degenerate_nm, color="k", lw=0.8, ls=":", label=f"degenerate {crystal.degenerate_nm:g} nm")
    _mark_t_deg(ax, t_deg)
    ax.set_ylabel("wavelength (nm)")
    ax.set_title("Collinear phase-matched wavelengths (none below $T_{deg}$)")
    _legend(ax)

    ax = axes[1]
    ax.plot(t, table["opening_angle_deg"], color="tab:green", label="degenerate pair, external half-angle")
    _mark_t_deg(ax, t_deg)
    ax.set_ylabel("opening angle in air (deg)")
    ax.set_title("Non-collinear emission angle (0 where collinear pairs exist)")
    _legend(ax)

    ax = axes[2]
    dk = np.abs(table["delta_k_per_m"].to_numpy())
    ax.plot(t, np.log10(np.where(dk > 0, dk, np.nan)), color="tab:purple", label=r"degenerate collinear $|\Delta k|$")
    _mark_t_deg(ax, t_deg)
    ax.set_ylabel(r"$\log_{10}(|\Delta k|$ / (rad/m))")
    ax.set_xlabel("crystal temperature (°C)")
    ax.set_title(r"Wave-vector mismatch $\Delta k = k_p - 2k_s - 2\pi/\Lambda(T)$ (<0 below, >0 above $T_{deg}$)")
    _legend(ax)
    fig.suptitle(_describe(crystal), fontsize=9)
    fig.tight_layout()
    path = out / "crystal_wavelengths_angle_dk.png"
    return save_figure(path, fig)  # atomic: never a half-written PNG


def _plot_spectrum_brightness(crystal: Crystal, table: pd.DataFrame, t: np.ndarray, t_deg: float, t_peak: float, out: Path) -> Path:
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    ax = axes[0]
    ax.plot(t, table["spectrum_mean_nm"], label="mean")
    ax.plot(t, table["spectrum_mode_nm"], label="mode (peak of density per nm)")
    _mark_t_deg(ax, t_deg)
    ax.set_ylabel("wavelength (nm)")
    ax.set_title(
        f"Pair spectrum (window {crystal.window_signal_min_nm:g}–{1 / (1 / crystal.pump_nm - 1 / crystal.window_signal_min_nm):.0f} nm): mean and mode"
    )
    _legend(ax)

    ax = axes[1]
    ax.plot(t, table["spectrum_std_nm"], label="standard deviation")
    ax.plot(t, table["spectrum_fwhm_nm"], label="FWHM of the peak holding the mode")
    _mark_t_deg(ax, t_deg)
    ax.set_ylabel("width (nm)")
    ax.set_title("Spectral width")
    _legend(ax)

    ax = axes[2]
    ax.plot(t, table["brightness_rel"], color="k", label="relative brightness")
    _mark_t_deg(ax, t_deg)
    ax.axvline(t_peak, color="tab:orange", lw=1, label=f"peak {t_peak:.2f} °C")
    acc = crystal.temperature_acceptance_K()
    ts = np.linspace(t.min(), t.max(), 2001)
    above = ts[crystal.brightness_rel(ts) >= 0.5]
    if above.size:
        ax.axvspan(above.min(), above.max(), color="tab:orange", alpha=0.15, label=f"FWHM acceptance {acc:.2f} K")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("brightness / max")
    ax.set_xlabel("crystal temperature (°C)")
    ax.set_title(
        r"Brightness into the fibres $\propto \int |G(\Delta k L/2)|^2\, d\omega$"
        if crystal.focused
        else r"Brightness $\propto \int \mathrm{sinc}^2(\Delta k L/2)\, d\omega$"
    )
    _legend(ax)
    fig.suptitle(_describe(crystal), fontsize=9)
    fig.tight_layout()
    path = out / "crystal_spectrum_brightness.png"
    return save_figure(path, fig)  # atomic: never a half-written PNG


def _plot_biphoton(crystal: Crystal, t_peak: float, out: Path) -> Path:
    lam = np.linspace(crystal.window_signal_min_nm, 1 / (1 / crystal.pump_nm - 1 / crystal.window_signal_min_nm), 4001)
    fig, ax = plt.subplots(figsize=(7, 4))
    for tc, style in ((25.0, "-"), (t_peak, "--")):
        ax.plot(lam, crystal.biphoton_amplitude(lam, tc), style, label=f"{tc:.2f} °C")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("signal wavelength (nm)")
    ax.set_ylabel(r"$|G(\Delta k L/2)|$ into the fibres" if crystal.focused else r"Re $\phi$ = sinc($\Delta k L/2$)  (Im $\phi$ = 0)")
    ax.set_title("Biphoton amplitude (monochromatic pump, 1-D)\nat 25 °C and at the peak-brightness temperature", fontsize=10)
    _legend(ax)
    fig.suptitle(_describe(crystal), fontsize=9)
    fig.tight_layout()
    path = out / "crystal_biphoton.png"
    return save_figure(path, fig)  # atomic: never a half-written PNG


def coupling_table(model: SourceModel, r_max_um: float = 150.0, z_max_um: float = 4000.0, r_step_um: float = 1.0, z_step_um: float = 20.0) -> pd.DataFrame:
    """The coupling efficiency on a grid of lateral offset ``r_um`` and lens separation ``z_um``."""
    r = np.arange(0.0, r_max_um + r_step_um / 2, r_step_um)
    z = np.arange(0.0, z_max_um + z_step_um / 2, z_step_um)
    rr, zz = np.meshgrid(r, z, indexing="ij")
    eta = model.coupling.efficiency(rr, 0.0, zz)
    return pd.DataFrame({"r_um": rr.ravel(), "z_um": zz.ravel(), "efficiency": eta.ravel()})


def plot_coupling(model: SourceModel, table: pd.DataFrame, out_dir: Path) -> Path:
    """The coupling map with its two cuts through the optimum, as ``coupling_map.png``."""
    c = model.coupling
    z0 = c.optimum_z_um
    r = np.sort(table["r_um"].unique())
    z = np.sort(table["z_um"].unique())
    grid = table.pivot(index="r_um", columns="z_um", values="efficiency").to_numpy()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    im = axes[0].pcolormesh(z, r, grid, shading="auto", cmap="viridis", vmin=0, vmax=1)
    axes[0].contour(z, r, grid, levels=[np.exp(-2), 0.5, 0.9], colors="w", linewidths=0.8)
    axes[0].axvline(z0, color="r", ls="--", lw=0.8)
    axes[0].set(xlabel="lens separation z [µm]", ylabel="lateral offset r [µm]", title=f"coupling efficiency (contours 1/e², 0.5, 0.9); Z0 = {z0:.0f} µm")
    bar = fig.colorbar(im, ax=axes[0], pad=0.02)
    bar.set_label("η", labelpad=2)
    rr = np.linspace(0, r.max(), 400)
    axes[1].plot(rr, c.efficiency(rr, 0.0, z0))
    axes[1].axhline(0.9, color="grey", ls=":", label="90 % (alignment criterion)")
    axes[1].set(xlabel="lateral offset r [µm] at z = Z0", ylabel="η", title="lateral cut")
    _legend(axes[1], below=True)
    zz = np.linspace(z.min(), z.max(), 400)
    axes[2].plot(zz, c.efficiency(0.0, 0.0, zz))
    axes[2].axvline(z0, color="r", ls="--", lw=0.8, label="Z0")
    axes[2].axhline(0.9, color="grey", ls=":", label="90 %")
    axes[2].set(xlabel="lens separation z [µm] at r = 0", ylabel="η", title="axial cut")
    _legend(axes[2], below=True)
    fig.subplots_adjust(wspace=0.32)  # room between the colourbar's label and the next panel's axis label
    fig.suptitle(f"Fibre-to-fibre Gaussian-mode coupling (waists {c.waists_um[0]:.1f} / {c.waists_um[1]:.1f} µm)")
    return save_figure(out_dir / "coupling_map.png", fig)


def summary_lines(model: SourceModel) -> list[str]:
    """The headline numbers of a design, one per line."""
    cr, c = model.crystal, model.coupling
    t_deg = cr.degeneracy_temperature_C()
    t_peak = cr.peak_brightness_temperature_C()
    bench = model.bench(t_peak)
    rate, share = _fibre_rates(model)
    share_text = "plane-wave limit: no collection geometry" if share is None else (f"{share:.2f} of the optimally focused rate, ξ = 2.84")
    return [
        f"degeneracy temperature        {t_deg:8.2f} °C   (collinear degenerate SPDC; none below)",
        f"peak brightness at            {t_peak:8.2f} °C   ({t_peak - t_deg:+.2f} K from degeneracy)",
        f"temperature acceptance (FWHM) {cr.temperature_acceptance_K():8.2f} K   (fibre-coupled, this geometry)",
        f"collection geometry           {_geometry(cr)}",
        f"pair rate into the fibres     {rate:8.0f} /s   at peak ({share_text})",
        f"free-space waists             {c.waists_um[0]:8.2f} / {c.waists_um[1]:.2f} µm (input / output)",
        f"coupling optimum Z0           {c.optimum_z_um:8.1f} µm  (peak η = {c.peak_efficiency:.4f})",
        f"lateral tolerance             {c.lateral_tolerance_um():8.1f} µm  (1/e²), {c.lateral_tolerance_um(0.9):.1f} µm (90 %)",
        f"axial tolerance               {c.axial_tolerance_um():8.1f} µm  (1/e²), {c.axial_tolerance_um(0.9):.1f} µm (90 %)",
        f"max count rate at peak        {bench.max_rate_hz:8.0f} /s   (noise {model.detector.noise_rate_hz:.0f} /s)",
    ]


def headline_table(model: SourceModel) -> pd.DataFrame:
    """The headline numbers of a design as a table: quantity, value (with its unit), what it means."""
    from . import fmt

    cr, c = model.crystal, model.coupling
    t_deg = cr.degeneracy_temperature_C()
    t_peak = cr.peak_brightness_temperature_C()
    bench = model.bench(t_peak)
    rate, share = _fibre_rates(model)
    q = fmt.quantity
    rows = [
        ("degeneracy temperature", q(t_deg, "°C", 4), "collinear degenerate SPDC; no collinear pairs below it"),
        ("peak brightness at", q(t_peak, "°C", 4), f"{t_peak - t_deg:+.2f} K from degeneracy"),
        ("temperature acceptance (FWHM)", q(cr.temperature_acceptance_K(), "K"), "fibre-coupled brightness ≥ half its peak, for this geometry"),
        ("collection geometry", _geometry(cr), "pump / signal / idler waists at the crystal's centre"),
        (
            "pair rate into the fibres",
            q(rate, "/s"),
            "at peak: source.pair_rate_per_mW_hz × pump power; "
            + ("plane-wave limit" if share is None else f"this geometry collects {share:.2f} of the optimally focused rate (ξ = 2.84, Boyd & Kleinman 1968)"),
        ),
        ("free-space waists", f"{q(c.waists_um[0], 'µm')} / {q(c.waists_um[1], 'µm')}", "input / output fibre"),
        ("coupling optimum Z0", q(c.optimum_z_um, "µm", 4), f"peak coupling efficiency η = {c.peak_efficiency:.4f}"),
        ("lateral tolerance", q(c.lateral_tolerance_um(), "µm"), f"1/e²; {q(c.lateral_tolerance_um(0.9), 'µm')} at 90 %"),
        ("axial tolerance", q(c.axial_tolerance_um(), "µm"), f"1/e²; {q(c.axial_tolerance_um(0.9), 'µm')} at 90 %"),
        ("max count rate at peak", q(bench.max_rate_hz, "/s"), f"noise {q(model.detector.noise_rate_hz, '/s')}"),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value", "meaning"])


_SOURCE_CAPTIONS = {
    "crystal_wavelengths_angle_dk.png": "Against the crystal temperature: the collinear phase-matched signal and idler "
    "wavelengths (none below the degeneracy temperature T_deg, dashed), the external opening angle of the degenerate "
    "non-collinear emission (zero where collinear pairs exist), and the degenerate collinear wave-vector mismatch |Δk| "
    "on a log scale.",
    "crystal_spectrum_brightness.png": "Against the crystal temperature: the mean and mode of the pair spectrum, its "
    "standard deviation and FWHM, and the relative brightness ∝ ∫ sinc²(ΔkL/2) dω with its peak and its FWHM "
    "temperature acceptance (shaded).",
    "crystal_biphoton.png": "The biphoton amplitude sinc(ΔkL/2) over the signal wavelength (monochromatic pump, 1-D "
    "plane-wave model) at 25 °C and at the peak-brightness temperature.",
    "coupling_map.png": "Fibre-to-fibre Gaussian-mode coupling efficiency η over lateral offset r and lens separation z "
    "(contours at 1/e², 0.5 and 0.9; dashed: the optimum Z0), and its lateral and axial cuts through the optimum with "
    "the 90 % alignment criterion.",
}


def _write_source_page(out: Path, scenario: Scenario, model: SourceModel, table: pd.DataFrame, step_K: float, figures: list[Path]) -> Path:
    from .html import Page

    cr = model.crystal
    t_deg, t_peak = cr.degeneracy_temperature_C(), cr.peak_brightness_temperature_C()
    t = table["temperature_C"].to_numpy()
    on_5K = np.isclose(t / 5.0, np.round(t / 5.0), atol=1e-6)
    every = max(1, int(round(5.0 / step_K)))
    rows, grid = (table[on_5K], "Every 5 K") if on_5K.sum() >= 3 else (table.iloc[::every], f"Every {every * step_K:g} K")
    shown = pd.concat([rows, crystal_table(cr, [t_deg, t_peak])]).sort_values("temperature_C")
    page = Page(f"Source characterisation — {scenario.name}", _describe(cr) + ".")
    page.heading("Headline numbers")
    page.table(headline_table(model), "The numbers a designer checks first.", table_id="headline", formatted=True)
    page.heading("Crystal against temperature")
    page.table(
        shown,
        f"{grid} from 0 to 100 °C, plus the degeneracy ({t_deg:.2f} °C) and peak-brightness "
        f"({t_peak:.2f} °C) temperatures; source_vs_temperature.csv has every {step_K:g} K. Collinear "
        "wavelengths are blank (—) below the degeneracy temperature, where no collinear solution exists.",
        table_id="crystal",
    )
    page.heading("Figures")
    for path in figures:
        page.figure(path, _SOURCE_CAPTIONS.get(path.name, path.stem.replace("_", " ")))
    return page.write(out / "report.html")


HEADLINE = "headline.json"


def write_headline(out: Path, model: SourceModel) -> Path:
    """``headline.json``: the headline numbers in full precision (what ``mission runs`` quotes, as the page does)."""
    import json

    from .files import write_text

    cr = model.crystal
    numbers = {
        "degeneracy_temperature_C": float(cr.degeneracy_temperature_C()),
        "peak_brightness_temperature_C": float(cr.peak_brightness_temperature_C()),
        "temperature_acceptance_K": float(cr.temperature_acceptance_K()),
        "coupling_optimum_z_um": float(model.coupling.optimum_z_um),
        "peak_coupling_efficiency": float(model.coupling.peak_efficiency),
    }
    return write_text(out / HEADLINE, json.dumps(numbers, indent=2) + "\n")


def write_source_report(out: Path, scenario: Scenario, step_K: float = 0.5, argv: list[str] | tuple[str, ...] = ()) -> tuple[list[str], list[Path]]:
    """Tabulate and draw a source design into ``out``; return the headline lines and the figures.

    Writes ``source_vs_temperature.csv`` (0-100 C in ``step_K`` steps), ``coupling_map.csv``
    (0-150 um lateral x 0-4000 um axial), the PNG figures, ``report.html`` and the provenance.
    """
    from ..scenario import dump_scenario

    model = SourceModel.from_config(scenario.source, scenario.bench)
    temps = np.round(np.arange(0.0, 100.0 + step_K / 2, step_K), 6)
    table = crystal_table(model.crystal, temps)
    cmap = coupling_table(model)
    lines = summary_lines(model)
    write_csv(out / "source_vs_temperature.csv", table)
    write_csv(out / "coupling_map.csv", cmap)
    write_headline(out, model)
    figures = plot_crystal(model.crystal, table, out) + [plot_coupling(model, cmap, out)]
    write_provenance(out, dump_scenario(scenario), ["mission.source", *argv], scenario.seed)
    _write_source_page(out, scenario, model, table, step_K, figures)
    return lines, figures
