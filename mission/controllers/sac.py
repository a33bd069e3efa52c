"""The trained SAC agent as a controller, and its weights-only policy file.

A policy file is two files side by side: ``NAME.safetensors`` (the actor's weights, no
pickled code: loading it cannot run anything) and ``NAME.safetensors.json`` (its spaces,
the MDP it was trained on and its provenance: the command, seed and steps). Inference is a
three-layer numpy forward pass, so neither torch nor stable-baselines3 is needed to *use* a
policy, only to train one (``mission train``).

The deterministic action of an SB3 SAC actor is ``tanh(mu(relu(W2 relu(W1 s + b1) + b2)))``
(stable-baselines3 ``sac/policies.py``: ``Actor.forward`` with ``deterministic=True`` and the
tanh squashing of ``SquashedDiagGaussianDistribution``).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ModelFileError
from .base import AlignTask, Controller, Measure, MoveTo
from .config import SACConfig
from .mdp import ObservationHistory, apply_action

__all__ = ["Policy", "SACController", "MDP_KEYS", "TRAIN_HINT", "train_hint", "SHIPPED_POLICIES", "resolve_policy_path"]


def _finite_number(value: object) -> bool:
    """A JSON number (not a boolean) that is finite as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return bool(np.isfinite(float(value)))
    except OverflowError:
        return False


#: The MDP settings a policy must have been trained with to be used with a scenario.
MDP_KEYS = ("t_step_s", "r_step_max_um", "theta_step_max_rad", "z_step_max_um", "observations", "r_scale_um", "z_scale_um")
TRAIN_HINT = "retrain to a new file: {command} SCENARIO.yaml{agent} --export NEW.safetensors"


def train_hint(agent: str = "sac", fly: bool = False) -> str:
    """How to get a policy that fits: into a *new* file (never the user's own policy's path); with ``fly``, the field to set."""
    from ..invocation import command

    hint = TRAIN_HINT.format(command=command("train"), agent="" if agent == "sac" else f" --agent {agent}")
    return hint + (f", then set controllers.{agent}.model_path to it" if fly else "")


#: A policy of 2 x 256 units is ~300 kB; a file far bigger is not one.
MAX_POLICY_BYTES = 50_000_000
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
    def from_state_dict(cls, state: dict, meta: dict) -> Policy:
        """Build from an SB3 actor state dict (numpy arrays or tensors)."""

        def arr(key):
            v = state[key]
            return np.asarray(v.detach().cpu().numpy() if hasattr(v, "detach") else v, dtype=np.float64)

        weights = tuple((arr(f"{k}.weight"), arr(f"{k}.bias")) for k in _LAYERS)
        return cls(weights, meta)

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (safetensors, weights only) and ``path.json`` (description)."""
        from safetensors.numpy import save_file

        from ..files import atomic_write, write_text

        path = Path(path)
        tensors = {}
        for k, (w, b) in zip(_LAYERS, self.weights):
            tensors[f"{k}.weight"] = np.ascontiguousarray(w, dtype=np.float32)
            tensors[f"{k}.bias"] = np.ascontiguousarray(b, dtype=np.float32)
        atomic_write(path, lambda p: save_file(tensors, str(p)))
        meta = {**self.meta, "weights_sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
        write_text(Path(str(path) + ".json"), json.dumps(meta, indent=2, sort_keys=True) + "\n")
        return path

    @classmethod
    def load(cls, path: str | Path) -> Policy:
        """Read and validate a policy file; anything wrong raises one :class:`ModelFileError` line.

        Checked in full before use: both files exist and are small, the JSON is an object with its
        ``mdp`` section, the tensors are exactly the three layers of an actor with consistent
        shapes, every weight is finite, and their SHA-256 equals ``weights_sha256`` in the JSON
        (a flipped byte is caught, not flown).
        """
        path = Path(path)
        hint = train_hint()
        meta_path = Path(str(path) + ".json")
        where = f"SAC policy {str(path)!r}"
        if not path.is_file() or not meta_path.is_file():
            raise ModelFileError(f"{where} (and its .json) not found: {hint}")
        bad = f"{where} is not a mission policy file:"
        try:
            for p in (path, meta_path):
                if p.stat().st_size > MAX_POLICY_BYTES:
                    raise ModelFileError(f"{bad} {p.name} is {p.stat().st_size} bytes, more than a policy ({MAX_POLICY_BYTES}); {hint}")
            raw = path.read_bytes()
            meta_text = meta_path.read_text(encoding="utf-8")
        except ModelFileError:
            raise
        except OSError as exc:
            raise ModelFileError(f"{where}: cannot read it ({exc.strerror or type(exc).__name__}); {hint}") from None
        except UnicodeDecodeError:
            raise ModelFileError(f"{bad} its .json is not UTF-8 text; {hint}") from None
        try:
            meta = json.loads(meta_text)
        except (ValueError, RecursionError) as exc:  # JSONDecodeError, an integer too long to convert, nesting too deep
            why = exc.msg if isinstance(exc, json.JSONDecodeError) else type(exc).__name__
            raise ModelFileError(f"{bad} its .json is not valid JSON ({why}); {hint}") from None
        if not isinstance(meta, dict) or not isinstance(meta.get("mdp"), dict):
            raise ModelFileError(f"{bad} its .json must be an object with an 'mdp' section (the MDP it was trained on); {hint}")
        for key, value in meta["mdp"].items():  # compared with the scenario's numbers later: numbers only
            if key in MDP_KEYS and not _finite_number(value):
                raise ModelFileError(f"{bad} its .json gives mdp.{key}={str(value)[:40]!r}, not a finite number; {hint}")
        digest = hashlib.sha256(raw).hexdigest()
        if meta.get("weights_sha256") != digest:
            raise ModelFileError(f"{bad} the weights do not match the sha256 recorded in its .json (a damaged or swapped file); {hint}")
        try:
            from safetensors.numpy import load as load_bytes
        except ImportError:
            raise ModelFileError("reading a SAC policy needs the safetensors package: pip install safetensors") from None
        try:
            state = load_bytes(raw)
        except Exception as exc:  # noqa: BLE001 - a foreign file: say which and how to fix it
            raise ModelFileError(f"{bad} not a safetensors file ({type(exc).__name__}); {hint}") from None
        expected = {f"{k}.{part}" for k in _LAYERS for part in ("weight", "bias")}
        if set(state) != expected:
            odd = sorted(set(state) ^ expected)
            raise ModelFileError(f"{bad} it holds {len(state)} tensors, not the actor's {len(expected)} (differs in {', '.join(odd[:3])}); {hint}")
        policy = cls.from_state_dict(state, meta)
        policy.validate(bad, hint)
        return policy

    def validate(self, where: str = "SAC policy:", hint: str = "") -> None:
        """Shapes that chain input -> 2 hidden layers -> 3 actions, and finite weights."""
        previous = None
        for name, (w, b) in zip(_LAYERS, self.weights):
            if w.ndim != 2 or b.shape != (w.shape[0],) or (previous is not None and w.shape[1] != previous):
                raise ModelFileError(f"{where} layer {name} has weights {w.shape} and bias {b.shape}, which do not chain; {hint}")
            if not (np.all(np.isfinite(w)) and np.all(np.isfinite(b))):
                raise ModelFileError(f"{where} layer {name} holds NaN or infinite weights; {hint}")
            previous = w.shape[0]
        if self.weights[-1][0].shape[0] != 3:
            raise ModelFileError(f"{where} it gives {self.weights[-1][0].shape[0]} actions, not 3 (dr, dtheta, dz); {hint}")

    def check(self, cfg: SACConfig, path: str | Path) -> None:
        """Raise :class:`ModelFileError` unless the policy was trained on ``cfg``'s MDP."""
        trained = self.meta.get("mdp", {})
        hint = train_hint(fly=True)
        if self.obs_size != 4 * cfg.observations or self.weights[-1][0].shape[0] != 3:
            raise ModelFileError(f"SAC policy {str(path)!r} expects a {self.obs_size}-D state; the scenario's MDP has {4 * cfg.observations}-D: {hint}")
        for key in MDP_KEYS:
            if key in trained and not np.isclose(float(trained[key]), float(getattr(cfg, key))):
                raise ModelFileError(
                    f"SAC policy {str(path)!r} was trained with {key}={trained[key]}, the scenario has controllers.sac.{key}={getattr(cfg, key)}: {hint}"
                )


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
    def from_config(cls, cfg: SACConfig) -> SACController:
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
