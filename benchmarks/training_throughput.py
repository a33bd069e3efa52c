"""SAC training throughput on mission/FiberAlign-v0: Table S1 settings vs stable-baselines3 defaults.

    python benchmarks/training_throughput.py [--steps 4000]

Both runs use the same environment, CPU, one torch thread; the figure is environment steps
per second once learning has started (the random warm-up is excluded). Printed as steps/s
and as the ratio, which is what carries over between machines.
"""

import argparse
import time

import gymnasium as gym
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback

import mission.rl  # noqa: F401  (registers mission/FiberAlign-v0; mission.controllers no longer does)
from mission.controllers.config import SACConfig


class Clock(BaseCallback):
    """Steps per second from step ``start`` on (also used by benchmarks/sbx_vs_sb3.py)."""

    def __init__(self, start):
        super().__init__()
        self.start, self.t0, self.n0 = start, None, None

    def _on_step(self):
        if self.num_timesteps == self.start:
            self.t0, self.n0 = time.perf_counter(), self.num_timesteps
        return True

    def rate(self):
        return (self.num_timesteps - self.n0) / (time.perf_counter() - self.t0)


def measure(kwargs, steps, warmup):
    env = gym.make("mission/FiberAlign-v0", scenario="scenarios/leo.yaml")
    model = SAC("MlpPolicy", env, seed=0, device="cpu", learning_starts=warmup, **kwargs)
    clock = Clock(warmup + 1)
    model.learn(steps + warmup, callback=clock)
    return clock.rate()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4000)
    a = ap.parse_args()
    torch.set_num_threads(1)
    c = SACConfig()
    ours = dict(batch_size=c.batch_size, learning_rate=c.learning_rate, gamma=c.gamma, buffer_size=c.buffer_size,
                train_freq=c.train_freq, gradient_steps=c.gradient_steps, tau=c.tau,
                policy_kwargs=dict(net_arch=[c.hidden_units, c.hidden_units]))
    r_ours = measure(ours, a.steps, 1000)
    r_def = measure({}, a.steps, 1000)
    print(f"Table S1 (batch {c.batch_size}, 2x{c.hidden_units}): {r_ours:.1f} steps/s")
    print(f"SB3 SAC defaults (batch 256, 2x256):        {r_def:.1f} steps/s")
    print(f"ratio Table S1 / defaults: {r_ours / r_def:.2f}")
