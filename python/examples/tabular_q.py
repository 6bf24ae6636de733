"""A Python learner on the paper's task: tabular Q-learning over the Discrete(13)
candidates, on a coarse grid of the grouped observation, in pure numpy. It prints the
failures per episode, in blocks, falling as it learns:

    .venv/bin/python python/examples/tabular_q.py [episodes]
"""

import sys

import numpy as np

import sfsl

IR_BINS = np.array([1.0, 300.0, 1000.0])  # nothing, far, near, very near
THETA_BINS = np.linspace(-180.0, 180.0, 9)[1:-1]  # eight sectors of the goal angle


def state(obs: np.ndarray) -> int:
    left, front, right = (int(np.searchsorted(IR_BINS, v)) for v in obs[:3])
    theta = int(np.searchsorted(THETA_BINS, obs[3]))
    return ((left * 4 + front) * 4 + right) * 8 + theta


def main(episodes: int = 3000, block: int = 250) -> None:
    # The paper's units (IR 0..3500, degrees): the bins above are in them.
    env = sfsl.EPuckNavigationEnv(observation="grouped", action="discrete", normalize=False)
    rng = np.random.default_rng(1)
    q = np.zeros((4 * 4 * 4 * 8, 13))
    alpha, gamma = 0.2, 0.9
    failures, reached = [], []
    obs, _ = env.reset(seed=1)
    for ep in range(episodes):
        if ep:
            obs, _ = env.reset()
        s, fails, done = state(obs), 0, False
        eps = max(0.02, 0.3 * (1.0 - ep / (0.6 * episodes)))
        while not done:
            a = int(rng.integers(13)) if rng.random() < eps else int(np.argmax(q[s] + 1e-9 * rng.random(13)))
            obs, r, terminated, truncated, info = env.step(a)
            s2 = state(obs)
            target = r if terminated else r + gamma * q[s2].max()
            q[s, a] += alpha * (target - q[s, a])
            s, fails, done = s2, fails + info["failure"], terminated or truncated
        failures.append(fails)
        reached.append(terminated)
        if (ep + 1) % block == 0:
            f, g = np.mean(failures[-block:]), np.mean(reached[-block:])
            print(f"episodes {ep + 2 - block:5d}-{ep + 1:5d}: {f:5.2f} failures/episode, goal reached {100 * g:5.1f}%")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3000)
