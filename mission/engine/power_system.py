"""The power subsystem: the array's generation, load shedding and the battery, as the engine steps it.

:class:`PowerSystem` reads the ``power`` section and calls the power physics of
:mod:`mission.power`: the array's output (:func:`~mission.power.solar_power_W`), the loads
(:func:`~mission.power.load_W`), where their electricity becomes heat
(:func:`~mission.power.node_dissipation_W`) and the battery (:class:`~mission.power.Battery`).
A step has two halves around the thermal step, because the oven heater's power is solved
inside it: :meth:`PowerSystem.heat_W` gives the thermal network the electrical heat of the
other loads (and the heat owed from the last step), :meth:`PowerSystem.step` then feeds the
battery with the array's output and every load, the heater's included. The battery's losses
and any unserved load of a step are known only after it, so they are owed to the structure's
heat of the next step: electrical energy delivered = heat given to the network + :attr:`heat_owed_J`.
"""

from __future__ import annotations

import numpy as np

from ..power import Battery, PowerConfig, load_W, node_dissipation_W, solar_power_W

__all__ = ["PowerSystem"]


class PowerSystem:
    """The array, the battery and the loads of one satellite.

    Args:
        cfg: the power section.
        bench_payload_W: the payload's dissipation on the bench [W] (``thermal.bench.dissipation_W``).
        floor_soc: the charge the scheduler keeps the battery above (``schedule.min_soc``, or the
            power section's ``min_soc``).
    """

    def __init__(self, cfg: PowerConfig, bench_payload_W: float, floor_soc: float):
        self.cfg = cfg
        self.battery = Battery.from_config(cfg)
        self.min_soc = floor_soc
        self.bench_payload_W = bench_payload_W
        self.heater_shed = False
        self.heat_owed_J = 0.0
        self.pending_alignment_s = 0.0  # alignment time since the last step, charged to the battery then
        self.min_soc_seen = self.battery.soc

    @property
    def soc(self) -> float:
        """The battery's state of charge now."""
        return self.battery.soc

    def add_alignment_s(self, dt_s: float) -> None:
        """Alignment that lasts ``dt_s`` from now: its draw is charged at the next steps."""
        self.pending_alignment_s += dt_s

    def begin_step(self, dt: float) -> float:
        """Start a step of ``dt``: shed the heater if the charge is low; the stage drivers' mean power [W].

        Alignment ran for ``pending_alignment_s`` of the last step: its average power is drawn
        (and heats the bench) now.
        """
        self.heater_shed = self.battery.soc <= self.cfg.heater_shed_soc
        align_W = self.cfg.alignment_power_W * min(self.pending_alignment_s, dt) / dt
        self.pending_alignment_s = max(0.0, self.pending_alignment_s - dt)
        return align_W

    def dissipation_W(self, alignment_W: float = 0.0) -> tuple[float, float]:
        """Electrical heat of the loads other than the heater: ``(structure_W, bench_W)`` [W]."""
        return node_dissipation_W(self.cfg, self.bench_payload_W, alignment_W)

    def heat_W(self, alignment_W: float, dt: float) -> tuple[float, float]:
        """The heat the thermal network gets this step: ``(structure_W, bench_W)`` [W], the owed heat included."""
        structure_W, bench_W = self.dissipation_W(alignment_W)
        owed_J, self.heat_owed_J = self.heat_owed_J, 0.0
        return structure_W + owed_J / dt, bench_W

    @property
    def heater_available_W(self) -> float | None:
        """What the power system grants the oven heater: nothing while it is shed, else what it asks."""
        return 0.0 if self.heater_shed else None

    def array_output_W(self, sunlit_fraction, array_cosine=1.0, distance_factor=1.0) -> list[float]:
        """The array's output at each orbit sample [W], as plain floats for the step loop.

        :func:`~mission.power.solar_power_W` over the samples at once: the sunlit fraction, the
        Sun's incidence on the array (``power.array`` and the attitude) and ``(1 AU / r)^2``.
        """
        out = np.broadcast_to(
            np.asarray(solar_power_W(np.asarray(sunlit_fraction, dtype=float), self.cfg, array_cosine, distance_factor), dtype=float), np.shape(sunlit_fraction)
        )
        return out.tolist()

    def step(self, dt: float, generation_W: float, heater_W: float, alignment_W: float) -> float:
        """Feed the battery for ``dt`` with the array's output (:meth:`array_output_W`) and every load;
        the unserved energy [Wh]."""
        led = self.battery.ledger
        losses0 = led.charge_loss_Wh + led.discharge_loss_Wh
        _, deficit = self.battery.step(dt, generation_W, load_W(self.cfg, heater_W, True, False) + alignment_W)
        self.heat_owed_J = (led.charge_loss_Wh + led.discharge_loss_Wh - losses0 - deficit) * 3600.0
        if self.battery.soc < self.min_soc_seen:
            self.min_soc_seen = self.battery.soc
        return deficit

    def flush_alignment_Wh(self) -> float:
        """At the end of a run: the alignment energy drawn since the last step [Wh] (then cleared)."""
        spent = self.cfg.alignment_power_W * self.pending_alignment_s / 3600
        self.pending_alignment_s = 0.0
        return spent
