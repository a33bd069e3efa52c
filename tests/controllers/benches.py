"""Benches and tasks the controller tests share (the leo.yaml source at its peak brightness)."""

from mission.controllers.base import AlignTask


def make_bench(source, offset=(0.0, 0.0, 0.0), start=None, stage=None):
    """A fresh leo bench with the optimum displaced by ``offset`` and the fibre at ``start``."""
    bench = source.bench(source.crystal.peak_brightness_temperature_C())
    if stage is not None:
        bench.stage = stage
    bench.optimum_offset_um = offset
    if start is not None:
        bench.position = bench.stage.clip(*start)
    return bench


def make_task(bench, **kw):
    """What a controller may know on ``bench`` (no truth unless given)."""
    kw.setdefault("truth", None)
    return AlignTask(
        max_rate_hz=bench.max_rate_hz, noise_rate_hz=float(bench.detector.rate(0.0)), z0_um=bench.z0_um, stage=bench.stage, start=bench.position, **kw
    )
