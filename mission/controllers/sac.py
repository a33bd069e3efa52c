"""The trained SAC agent as a controller, and its weights-only policy file.

A policy file is two files side by side: ``NAME.safetensors`` (the actor's weights, no
pickled code: loading it cannot run anything) and ``NAME.safetensors.json`` (its spaces,
the MDP it was trained on and its provenance: the command, seed and steps). Inference is a
three-layer numpy forward pass, so neither torch nor stable-baselines3 is needed to *use* a
policy, only to train one (``python -m mission.train``).

The deterministic action of an SB3 SAC actor is ``tanh(mu(relu(W2 relu(W1 s + b1) + b2)))``
(stable-baselines3 ``sac/policies.py``: ``Actor.forward`` with ``deterministic=True`` and the
tanh squashing of ``SquashedDiagGaussianDistribution``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ModelFileError
from .base import AlignTask, Controller, Measure, MoveTo
from .config import SACConfig
from .mdp import ObservationHistory, apply_action

__all__ = ["Policy", "SACController", "MDP_KEYS", "TRAIN_HINT", "SHIPPED_POLICIES", "resolve_policy_path"]

#: The MDP settings a policy must have been trained with to be used with a scenario.
MDP_KEYS = ("t_step_s", "r_step_max_um", "theta_step_max_rad", "z_step_max_um", "observations", "r_scale_um", "z_scale_um")
TRAIN_HINT = "train one with: python -m mission.train scenarios/leo.yaml --export {path}"
#: The policies shipped inside the package (``mission/models/``), found by file name.
SHIPPED_POLICIES = Path(__file__).resolve().parent.parent / "models"
_LAYERS = ("latent_pi.0", "latent_pi.2", "mu")


@dataclass(frozen=True)
class Policy:
    """A deterministic SAC actor in numpy.

    Attributes:
        weights: ``(W, b)`` of each layer, input to output.
        meta: the JSON description (spaces, MDP settings, provenance).
    """

    weights: tuple[tuple[np.ndarray, np.ndarray], ...]
    meta: dict

    @property
    def obs_size(self) -> int:
        return int(self.weights[0][0].shape[1])

    def act(self, state: np.ndarray) -> np.ndarray:
        """The deterministic action in [-1, 1]^3 for a state (or a batch of states)."""
        h = np.asarray(state, dtype=np.float64)
        for i, (w, b) in enumerate(self.weights):
            h = h @ w.T + b
            if i < len(self.weights) - 1:
                h = np.maximum(h, 0.0)
        return np.tanh(h)

    @classmethod
    def from_state_dict(cls, state: dict, meta: dict) -> "Policy":
        """Build from an SB3 actor state dict (numpy arrays or tensors)."""
        def arr(key):
            v = state[key]
            return np.asarray(v.detach().cpu().numpy() if hasattr(v, "detach") else v, dtype=np.float64)

        weights = tuple((arr(f"{k}.weight"), arr(f"{k}.bias")) for k in _LAYERS)
        return cls(weights, meta)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (safetensors, weights only) and ``path.json`` (description)."""
        from safetensors.numpy import save_file

        from ..reporting.files import atomic_write, write_text

        path = Path(path)
        tensors = {}
        for k, (w, b) in zip(_LAYERS, self.weights):
            tensors[f"{k}.weight"] = np.ascontiguousarray(w, dtype=np.float32)
            tensors[f"{k}.bias"] = np.ascontiguousarray(b, dtype=np.float32)
        atomic_write(path, lambda p: save_file(tensors, str(p)))
        write_text(Path(str(path) + ".json"), json.dumps(self.meta, indent=2, sort_keys=True) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Policy":
        """Read a policy file; a missing or malformed one raises :class:`ModelFileError`."""
        path = Path(path)
        hint = TRAIN_HINT.format(path=path)
        meta_path = Path(str(path) + ".json")
        if not path.is_file() or not meta_path.is_file():
            raise ModelFileError(f"SAC policy {str(path)!r} (and its .json) not found: {hint}")
        try:
            from safetensors.numpy import load_file

            state = load_file(str(path))
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
            policy = cls.from_state_dict(state, meta)
        except ImportError:
            raise ModelFileError("reading a SAC policy needs the safetensors package: pip install safetensors") from None
        except Exception as exc:  # a truncated or foreign file: say which and how to fix it
            raise ModelFileError(f"SAC policy {str(path)!r} is not a mission policy file ({type(exc).__name__}: {exc}); {hint}") from None
        return policy

    def check(self, cfg: SACConfig, path: str | Path) -> None:
        """Raise :class:`ModelFileError` unless the policy was trained on ``cfg``'s MDP."""
        trained = self.meta.get("mdp", {})
        hint = TRAIN_HINT.format(path=path)
        if self.obs_size != 4 * cfg.observations or self.weights[-1][0].shape[0] != 3:
            raise ModelFileError(f"SAC policy {str(path)!r} expects a {self.obs_size}-D state; the scenario's MDP has "
                                 f"{4 * cfg.observations}-D: {hint}")
        for key in MDP_KEYS:
            if key in trained and not np.isclose(float(trained[key]), float(getattr(cfg, key))):
                raise ModelFileError(f"SAC policy {str(path)!r} was trained with {key}={trained[key]}, the scenario has "
                                     f"controllers.sac.{key}={getattr(cfg, key)}: {hint}")


def resolve_policy_path(model_path: str | Path) -> Path:
    """Where a policy named in a scenario is: the path itself if it exists, else a shipped one.

    A relative path is tried from the working folder first; a path that is not there but whose
    file name is one of the shipped policies (``sac_leo.safetensors``, also written
    ``models/sac_leo.safetensors``) resolves to the copy inside the installed package, so the
    default works from any folder and from a wheel.
    """
    path = Path(model_path)
    if path.exists():
        return path
    shipped = SHIPPED_POLICIES / path.name
    return shipped if shipped.is_file() else path


class SACController(Controller):
    """The trained SAC agent: move by the policy's action, count for ``t_step_s``, repeat.

    Args:
        policy: the actor.
        cfg: the MDP settings (must match the policy's).
    """

    name = "sac"

    def __init__(self, policy: Policy, cfg: SACConfig):
        self.policy = policy
        self.cfg = cfg

    @classmethod
    def from_config(cls, cfg: SACConfig) -> "SACController":
        """Load the policy file ``cfg.model_path`` (see :func:`resolve_policy_path`) and check it fits."""
        path = resolve_policy_path(cfg.model_path)
        policy = Policy.load(path)
        policy.check(cfg, path)
        return cls(policy, cfg)

    def run(self, task: AlignTask, rng: np.random.Generator):
        history = ObservationHistory(self.cfg, task.z0_um, task.max_rate_hz)
        reading = yield Measure(self.cfg.t_step_s)
        state = history.reset(reading.position, reading.rate_hz)
        position = reading.position
        while True:
            action = self.policy.act(state)
            position = yield MoveTo(*apply_action(self.cfg, position, action))
            reading = yield Measure(self.cfg.t_step_s)
            state = history.push(reading.position, reading.rate_hz)
