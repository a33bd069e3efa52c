"""The SAC implementations training can use: stable-baselines3 (default) or SBX (JAX, optional).

Both train the same actor (two ReLU layers, a mean head, a tanh squash) and export it to the
same weights-only policy file (:class:`mission.controllers.sac.Policy`), so a policy does not
say, and need not say, which one trained it (its ``.json`` does, under ``backend``).

Measured on ``mission/FiberAlign-v0`` with Table S1's settings, one CPU thread each, in one run
(``python benchmarks/sbx_vs_sb3.py``): SBX is ~5x faster (README, "Training throughput"), so it
is offered as the ``sbx`` extra (``pip install -e '.[sbx]'``); stable-baselines3 stays the
default because it is the paper's and the shipped policies' trainer.

SBX's actor (``sbx/common/policies.py``: ``SquashedGaussianActor``) is flax ``Dense_0``,
``Dense_1`` (ReLU), ``Dense_2`` (mean), ``Dense_3`` (log std); its deterministic action is the
mode of the tanh-transformed Gaussian, ``tanh(mean)``, as in SB3. A flax kernel is
``(in, out)``, the transpose of a torch weight.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import MissionError

__all__ = ["BACKENDS", "sac_class", "actor_state_dict"]

BACKENDS = ("sb3", "sbx")


def sac_class(backend: str = "sb3") -> tuple[Any, dict[str, Any]]:
    """``(SAC class, extra constructor kwargs)`` of a backend; a one-line error when it is not installed."""
    if backend == "sb3":
        try:
            from stable_baselines3 import SAC
        except ImportError:
            raise MissionError("training needs the 'rl' extra: pip install torch==2.13.0 && pip install -e '.[rl]'") from None
        return SAC, {"device": "cpu"}
    if backend == "sbx":
        import os

        # One CPU thread, like torch.set_num_threads(1) for SB3 (small networks: threads cost more than they give).
        os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
        os.environ.setdefault("JAX_PLATFORMS", "cpu")
        try:
            from sbx import SAC as SBXSAC
        except ImportError:
            raise MissionError("--backend sbx needs the 'sbx' extra: pip install -e '.[sbx]' (CPU jax from PyPI)") from None
        return SBXSAC, {}
    raise MissionError(f"--backend={backend!r}: choose from {', '.join(BACKENDS)}")


def actor_state_dict(model: Any) -> dict[str, np.ndarray]:
    """The actor's weights under SB3's names (``latent_pi.0``, ``latent_pi.2``, ``mu``), from either backend."""
    actor = getattr(model, "actor", None)
    if actor is not None and hasattr(actor, "state_dict"):  # stable-baselines3 (torch)
        return {k: v.detach().cpu().numpy() for k, v in actor.state_dict().items()}
    params = model.policy.actor_state.params["params"]  # SBX (flax)
    out = {}
    for ours, theirs in (("latent_pi.0", "Dense_0"), ("latent_pi.2", "Dense_1"), ("mu", "Dense_2")):
        out[f"{ours}.weight"] = np.asarray(params[theirs]["kernel"], dtype=np.float64).T
        out[f"{ours}.bias"] = np.asarray(params[theirs]["bias"], dtype=np.float64)
    return out
