"""The source report's coupling map: the colourbar's label clear of the next panel's axis label (issue 23)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from mission.reporting import source_report  # noqa: E402
from mission.scenario import load_scenario  # noqa: E402
from mission.source.model import SourceModel  # noqa: E402


def test_coupling_map_labels_do_not_overlap(smoke_path, tmp_path, monkeypatch):
    scenario = load_scenario(smoke_path)
    model = SourceModel.from_config(scenario.source, scenario.bench)
    kept = {}

    def keep(path, fig, tight=True):
        kept["fig"] = fig
        return path

    monkeypatch.setattr(source_report, "save_figure", keep)
    source_report.plot_coupling(model, source_report.coupling_table(model, r_max_um=60.0, z_max_um=3000.0), tmp_path)
    fig = kept["fig"]
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    bar = next(ax for ax in fig.axes if ax.get_label() == "<colorbar>")
    label = bar.yaxis.label.get_window_extent(renderer)
    ticks = [t.get_window_extent(renderer) for t in bar.get_yticklabels() if t.get_text()]
    right = fig.axes[1]
    neighbour = [right.yaxis.label.get_window_extent(renderer)] + [t.get_window_extent(renderer) for t in right.get_yticklabels() if t.get_text()]
    # Clear of each other by a few pixels (the old layout left the two "η" labels 1 px apart: they read as one).
    gap = min(other.x0 for other in neighbour) - max(box.x1 for box in [label, *ticks])
    assert gap >= 8, gap
    import matplotlib.pyplot as plt

    plt.close(fig)
