"""Steps per second from Python, all in one run so the ratios are fair on a noisy machine:

- the single env through ``gymnasium.make`` (discrete and continuous) beside Gymnasium's
  CartPole-v1, and the ``action_space.sample()`` loop of the discrete form;
- the vector env (one call into Rust per step of all robots) at 64 and 1024 robots on one
  thread and on all of them (``RAYON_NUM_THREADS``), each in a fresh process;
- the machine's own ceiling: two single-thread processes of the 1024-robot vector env side
  by side, their robot-steps added.

Each figure is the median of ``repeats`` interleaved runs (default 5)::

    python python/examples/bench.py [repeats]
"""

import os
import statistics
import subprocess
import sys
import time

import gymnasium
import numpy as np

import sfsl  # noqa: F401  (registers sfsl/EPuckNavigation-v0)


def single(env_id: str, steps: int = 100_000, sample: bool = False, **kwargs) -> float:
    env = gymnasium.make(env_id, **kwargs)
    env.reset(seed=1)
    env.action_space.seed(1)
    if kwargs.get("action") == "continuous":
        actions = list(np.random.default_rng(0).uniform(-1, 1, size=(steps, 1)).astype(np.float32))
    else:
        actions = [int(a) for a in np.random.default_rng(0).integers(0, env.action_space.n, size=steps)]
    t = time.perf_counter()
    if sample:
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(env.action_space.sample())
            if terminated or truncated:
                env.reset()
    else:
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
    return steps / (time.perf_counter() - t)


# One process's vector env: waits for "go" on stdin (so two can start together), then
# prints its robot-steps per second.
VECTOR = """
import sys, time, numpy as np, sfsl
n, calls = int(sys.argv[1]), int(sys.argv[2])
env = sfsl.EPuckNavigationVectorEnv(num_envs=n)
env.reset(seed=1)
actions = np.random.default_rng(0).uniform(-1, 1, size=(calls, n, 1)).astype(np.float32)
for a in actions[:20]:
    env.step(a)
sys.stdin.readline()
t = time.perf_counter()
for a in actions:
    env.step(a)
print(n * calls / (time.perf_counter() - t), flush=True)
"""


def vector(n: int, threads: str, processes: int = 1) -> float:
    """Robot-steps per second of `processes` vector envs of `n` robots side by side (each
    on `threads` threads), added."""
    env = dict(os.environ, RAYON_NUM_THREADS=threads)
    calls = max(200, 1_500_000 // n)  # about half a second a measurement
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", VECTOR, str(n), str(calls)],
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        for _ in range(processes)
    ]
    # Each process waits, imports done, for the word to start; they get it together.
    for p in procs:
        p.stdin.write("go\n")
    for p in procs:
        p.stdin.flush()
    total = 0.0
    for p in procs:
        out, _ = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"the vector env's process failed ({p.returncode})")
        total += float(out)
    return total


def main(repeats: int = 5) -> None:
    cores = str(os.cpu_count() or 1)
    cases = {
        "CartPole-v1, gymnasium.make": lambda: single("CartPole-v1"),
        "sfsl discrete, gymnasium.make": lambda: single("sfsl/EPuckNavigation-v0", action="discrete"),
        "sfsl continuous, gymnasium.make": lambda: single("sfsl/EPuckNavigation-v0", action="continuous"),
        "sfsl discrete, action_space.sample()": lambda: single(
            "sfsl/EPuckNavigation-v0", steps=50_000, sample=True, action="discrete"
        ),
        "vector env, 64 robots, 1 thread": lambda: vector(64, "1"),
        f"vector env, 64 robots, {cores} threads": lambda: vector(64, cores),
        "vector env, 1024 robots, 1 thread": lambda: vector(1024, "1"),
        f"vector env, 1024 robots, {cores} threads": lambda: vector(1024, cores),
        f"{cores} processes of 1024 robots, 1 thread each": lambda: vector(1024, "1", int(cores)),
    }
    rates: dict = {k: [] for k in cases}
    for _ in range(repeats):
        for k, f in cases.items():
            rates[k].append(f())
    med = {k: statistics.median(v) for k, v in rates.items()}
    cart = med["CartPole-v1, gymnasium.make"]
    print(f"sfsl {sfsl.__version__}, gymnasium {gymnasium.__version__}, numpy {np.__version__}, {cores} cores")
    for k, v in rates.items():
        ratio = f"{med[k] / cart:5.1f}x CartPole" if "gymnasium.make" in k or "sample" in k else ""
        unit = "robot-steps/s" if "robots" in k else "steps/s"
        print(f"{k:45} {med[k]:>12,.0f} {unit} (median of {repeats}; {min(v):,.0f} .. {max(v):,.0f}) {ratio}")
    for n in (64, 1024):
        one, many = med[f"vector env, {n} robots, 1 thread"], med[f"vector env, {n} robots, {cores} threads"]
        print(f"vector env, {n} robots: {many / one:.2f}x on {cores} threads against 1")
    ceiling = med[f"{cores} processes of 1024 robots, 1 thread each"]
    one = med["vector env, 1024 robots, 1 thread"]
    many = med[f"vector env, 1024 robots, {cores} threads"]
    print(
        f"the machine's ceiling: {cores} single-thread processes side by side give {ceiling / one:.2f}x one; "
        f"{cores} threads in one process reach {many / ceiling:.0%} of it"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
