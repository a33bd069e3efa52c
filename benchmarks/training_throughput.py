"""SAC training throughput of an agent: its own settings vs stable-baselines3 defaults.

    python benchmarks/training_throughput.py [--steps 4000] [--agent sac|sac_mission]

Both runs use the agent's environment (``sac``: mission/FiberAlign-v0 with Table S1;
``sac_mission``: mission/FiberAlignMission-v0), the SAC settings the trainer builds
(:meth:`mission.rl.agents.Agent.sb3_kwargs`, with and without ``--sb3-defaults``), CPU, one torch
thread; the figure is environment steps per second once learning has started (the random
warm-up is excluded). Printed as steps/s and as the ratio, which is what carries over between
machines.
"""

import argparse
import time

import gymnasium as gym
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback

import mission.rl  # noqa: F401  (registers mission/FiberAlign-v0; mission.controllers no longer does)
from mission.rl.agents import make_agent
from mission.scenario import load_scenario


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


def measure(agent, steps, warmup):
    env = gym.make(agent.env_id, scenario=agent.scenario)
    kwargs = {**agent.sb3_kwargs(), "learning_starts": warmup}
    model = SAC("MlpPolicy", env, seed=0, device="cpu", **kwargs)
    clock = Clock(warmup + 1)
    model.learn(steps + warmup, callback=clock)
    return clock.rate()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--agent", default="sac", choices=("sac", "sac_mission"))
    a = ap.parse_args()
    torch.set_num_threads(1)
    sc = load_scenario("scenarios/leo.yaml")
    ours, theirs = make_agent(a.agent, sc), make_agent(a.agent, sc, sb3_defaults=True)
    c = ours.cfg
    r_ours = measure(ours, a.steps, 1000)
    r_def = measure(theirs, a.steps, 1000)
    print(f"{a.agent} settings (batch {c.batch_size}, 2x{c.hidden_units}): {r_ours:.1f} steps/s")
    print(f"SB3 SAC defaults (batch 256, 2x256):        {r_def:.1f} steps/s")
    print(f"ratio ours / defaults: {r_ours / r_def:.2f}")
