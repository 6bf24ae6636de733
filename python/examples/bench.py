"""Steps per second from Python: the single env through gymnasium.make, and the vector
env (one call into Rust per step of all robots). Run from the repository root:

    .venv/bin/python python/examples/bench.py
"""

import time

import gymnasium
import numpy as np

import sfsl  # noqa: F401  (registers sfsl/EPuckNavigation-v0)


def single(steps: int = 200_000) -> float:
    env = gymnasium.make("sfsl/EPuckNavigation-v0", arena="arenas/training.toml", action="discrete")
    env.reset(seed=1)
    actions = np.random.default_rng(0).integers(0, 13, size=steps)
    t = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(int(a))
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t)


def vector(n: int = 64, calls: int = 5_000) -> float:
    env = sfsl.EPuckNavigationVectorEnv(num_envs=n, arena="arenas/training.toml")
    env.reset(seed=1)
    actions = np.random.default_rng(0).uniform(-45, 45, size=(calls, n))
    t = time.perf_counter()
    for a in actions:
        env.step(a)
    return n * calls / (time.perf_counter() - t)


if __name__ == "__main__":
    for name, f in [("single env, gymnasium.make", single), ("vector env, 64 robots", vector)]:
        rates = sorted(f() for _ in range(3))
        print(f"{name:30} {rates[1]:>12,.0f} steps/s (median of 3; {rates[0]:,.0f} .. {rates[2]:,.0f})")
