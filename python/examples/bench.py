"""Steps per second from Python, beside Gymnasium's CartPole-v1 in the same run: the
single env through ``gymnasium.make`` (discrete and continuous), and the vector env (one
call into Rust per step of all robots) at 64 and 1024 robots on one thread and on all
of them (``RAYON_NUM_THREADS``). Medians of five runs, interleaved::

    python python/examples/bench.py
"""

import os
import statistics
import subprocess
import sys
import time

import gymnasium
import numpy as np

import sfsl  # noqa: F401  (registers sfsl/EPuckNavigation-v0)


def single(env_id: str, steps: int = 100_000, **kwargs) -> float:
    env = gymnasium.make(env_id, **kwargs)
    env.reset(seed=1)
    if kwargs.get("action") == "continuous":
        actions = list(np.random.default_rng(0).uniform(-1, 1, size=(steps, 1)).astype(np.float32))
    else:
        actions = [int(a) for a in np.random.default_rng(0).integers(0, env.action_space.n, size=steps)]
    t = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t)


VECTOR = """
import sys, time, numpy as np, sfsl
n, calls = int(sys.argv[1]), int(sys.argv[2])
env = sfsl.EPuckNavigationVectorEnv(num_envs=n)
env.reset(seed=1)
actions = np.random.default_rng(0).uniform(-1, 1, size=(calls, n, 1)).astype(np.float32)
t = time.perf_counter()
for a in actions:
    env.step(a)
print(n * calls / (time.perf_counter() - t))
"""


def vector(n: int, threads: str) -> float:
    env = dict(os.environ, RAYON_NUM_THREADS=threads)
    calls = max(200, 1_500_000 // n)  # about a second a measurement
    out = subprocess.run([sys.executable, "-c", VECTOR, str(n), str(calls)], env=env, capture_output=True, text=True)
    return float(out.stdout)


def main(repeats: int = 5) -> None:
    cores = str(os.cpu_count() or 1)
    cases = {
        "CartPole-v1, gymnasium.make": lambda: single("CartPole-v1"),
        "sfsl discrete, gymnasium.make": lambda: single("sfsl/EPuckNavigation-v0", action="discrete"),
        "sfsl continuous, gymnasium.make": lambda: single("sfsl/EPuckNavigation-v0", action="continuous"),
        "vector env, 64 robots, 1 thread": lambda: vector(64, "1"),
        f"vector env, 64 robots, {cores} threads": lambda: vector(64, cores),
        "vector env, 1024 robots, 1 thread": lambda: vector(1024, "1"),
        f"vector env, 1024 robots, {cores} threads": lambda: vector(1024, cores),
    }
    rates: dict = {k: [] for k in cases}
    for _ in range(repeats):
        for k, f in cases.items():
            rates[k].append(f())
    med = {k: statistics.median(v) for k, v in rates.items()}
    cart = med["CartPole-v1, gymnasium.make"]
    for k, v in rates.items():
        ratio = f"{med[k] / cart:5.1f}x CartPole" if "make" in k else ""
        print(f"{k:40} {med[k]:>12,.0f} steps/s (median of {repeats}; {min(v):,.0f} .. {max(v):,.0f}) {ratio}")
    for n in (64, 1024):
        one, many = med[f"vector env, {n} robots, 1 thread"], med[f"vector env, {n} robots, {cores} threads"]
        print(f"vector env, {n} robots: {many / one:.2f}x on {cores} threads against 1")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
