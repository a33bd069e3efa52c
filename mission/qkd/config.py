"""The key's scenario section: BBM92's error correction, security parameters and coincidence window."""

from __future__ import annotations

from dataclasses import dataclass

from ..schema import spec

__all__ = ["QkdConfig"]


@dataclass(frozen=True)
class QkdConfig:
    """BBM92 with a CW SPDC source: how coincidences become secure key (``link.qkd``)."""

    intrinsic_qber: float = spec(0.01, doc="error rate of the true coincidences, (1 - V)/2 for an entanglement visibility V (0.01: V = 98 %)", ge=0, lt=0.5)
    ec_efficiency: float = spec(1.1, doc="error-correction inefficiency f: leak_EC = f n h(QBER) (1 = Shannon limit)", ge=1, le=2)
    eps_sec: float = spec(1e-10, doc="secrecy parameter of the finite key (Tomamichel et al. 2012)", gt=0, lt=1)
    eps_cor: float = spec(1e-15, doc="correctness parameter of the finite key (Tomamichel et al. 2012)", gt=0, lt=1)
    coincidence_window_ns: float = spec(1.0, doc="full width of the coincidence window [ns]", gt=0, le=1e4)
    optimise_window: bool = spec(
        True, doc="choose each pass's coincidence window (0.1x to 10x the set one) for the most finite key, as a ground team would in post-processing"
    )
    sample_s: float = spec(10.0, doc="time step of the link and key integration across a pass [s]", ge=0.5, le=120)
