"""SAC training throughput on mission/FiberAlign-v0: stable-baselines3 (torch) vs SBX (JAX), in one run.

    python benchmarks/sbx_vs_sb3.py [--steps 3000] [--warmup 1000] [--repeats 2]

Both use the same environment, the same Table S1 settings (batch 128, lr 3e-4, gamma 0.0003,
2 x 256 ReLU, one gradient step per environment step), CPU only and one thread each (torch:
``set_num_threads(1)``; JAX/XLA: single-threaded Eigen, one intra-op thread, set before JAX is
imported). The figure is environment steps per second once learning has started (the random
warm-up is excluded; SBX's first update also pays JAX's compilation, which the warm-up
window after ``learning_starts`` absorbs: the clock starts ``warmup // 2`` steps after
learning starts). The two backends alternate ``--repeats`` times so that a shared machine's
load falls on both; the ratio is what carries over between machines.

Needs the ``rl`` extra and ``pip install sbx-rl`` (CPU jax from PyPI; without it only SB3 is
measured).

Measured on the 2-core shared machine, 2026-12-15, three runs of this script:

| run | load | SB3 steps/s | SBX steps/s | SBX / SB3 (best; mean) |
|---|---|---|---|---|
| ``--steps 1500 --repeats 3`` | quietest (load ~1.6-3) | 95.7, 85.2, 94.9 | 144.0, 139.2, 159.2 | 1.66; 1.60 |
| ``--steps 2000 --repeats 2`` | the test suite running | 36.4, 67.0 | 103.5, 82.9 | 1.54; 1.80 |
| ``--steps 2000 --repeats 2`` | a training run beside it | 13.8, 17.7 | 96.5, 84.1 | 5.45; 5.74 |
| ``--steps 3000 --repeats 3`` | quiet (the lead's re-measure, issue 10) | 103.0, 93.9, 85.5 | 165.1, 151.8, 142.3 | 1.60; 1.63 |

SBX suffers less from a loaded machine (one compiled XLA call per update instead of many small
torch ops), but on the quiet runs it is 1.6x (twice, 4 500 and 9 000 steps per backend), below
the issue's 2x bar, so it is not offered as a training backend; stable-baselines3 stays the
only one. (A 1 200-step, one-repeat check once gave 1.99x: too short, JAX's compilation and
the machine's noise dominate it.)
"""

import argparse
import os

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
os.environ.setdefault("JAX_PLATFORMS", "cpu")

import gymnasium as gym  # noqa: E402
import torch  # noqa: E402
from training_throughput import Clock  # noqa: E402  (this folder is on sys.path when run as a script)

import mission.rl  # noqa: E402,F401  (registers the environment ids)
from mission.controllers.config import SACConfig  # noqa: E402


def settings():
    c = SACConfig()
    return dict(
        batch_size=c.batch_size,
        learning_rate=c.learning_rate,
        gamma=c.gamma,
        buffer_size=c.buffer_size,
        train_freq=c.train_freq,
        gradient_steps=c.gradient_steps,
        tau=c.tau,
        policy_kwargs=dict(net_arch=[c.hidden_units, c.hidden_units]),
    )


def measure(algo, steps, warmup, **extra):
    env = gym.make("mission/FiberAlign-v0", scenario="scenarios/leo.yaml")
    model = algo("MlpPolicy", env, seed=0, learning_starts=warmup, verbose=0, **settings(), **extra)
    clock = Clock(warmup + warmup // 2)
    model.learn(steps + warmup + warmup // 2, callback=clock)
    return clock.rate()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(1)
    from stable_baselines3 import SAC as SB3SAC

    try:
        import jax
        from sbx import SAC as SBXSAC
    except ImportError:
        SBXSAC = None
        print("SBX not installed (pip install sbx-rl): stable-baselines3 only")
    sb3, sbx = [], []
    for _ in range(a.repeats):
        sb3.append(measure(SB3SAC, a.steps, a.warmup, device="cpu"))
        if SBXSAC is not None:
            sbx.append(measure(SBXSAC, a.steps, a.warmup))
    print(
        f"stable-baselines3 {__import__('stable_baselines3').__version__} (torch {torch.__version__}, 1 thread): "
        + ", ".join(f"{r:.1f}" for r in sb3)
        + " steps/s"
    )
    if sbx:
        print(
            f"SBX {__import__('sbx').__version__} (jax {jax.__version__}, {jax.devices()[0].platform}, 1 thread): "
            + ", ".join(f"{r:.1f}" for r in sbx)
            + " steps/s"
        )
        print(f"ratio SBX / SB3 (best of each): {max(sbx) / max(sb3):.2f}; (mean): {sum(sbx) / len(sbx) / (sum(sb3) / len(sb3)):.2f}")
