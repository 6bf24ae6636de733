"""Deep RL beside SFSL in the paper's terms (issue 23): Stable-Baselines3's DQN (discrete
actions) and PPO (continuous) trained under the paper's protocol, each with the whole
control and with the paper's learner's share of it only (``seek_rule``: the fixed rule
seeks the goal, the network acts in the avoidance behaviour), beside the engine's FSL,
SFSL and SFSL-P on the same run seeds, episode draws and test arenas. Prints a Markdown
table (docs/findings.md quotes it) and writes the rows as JSON::

    python python/examples/deep_rl.py --runs 5 --seed 1 --out deep-rl.json

One thread for torch, so two of these can run side by side (``--only dqn`` / ``ppo``).
"""

import argparse
import json
import time

import numpy as np
import torch

import sfsl.protocol


def dqn(env, seed):
    from stable_baselines3 import DQN

    return DQN("MlpPolicy", env, learning_starts=1_000, buffer_size=50_000, exploration_fraction=0.1,
               train_freq=4, target_update_interval=1_000, seed=seed, device="cpu")


def ppo(env, seed):
    from stable_baselines3 import PPO

    return PPO("MlpPolicy", env, n_steps=1024, batch_size=64, seed=seed, device="cpu")


def engine(method, runs, seed, seek_rule=False):
    t0 = time.perf_counter()
    row = sfsl.protocol.run(lambda s: sfsl.protocol.NativeAgent(method, s), runs=runs, seed=seed)
    row["wall_s"] = [(time.perf_counter() - t0) / runs] * runs
    return row


def line(name, row):
    m = row["mean"]
    runs = row["runs"]
    routes = sum(r["test_routes"] for r in runs)
    reached = sum(r["test_reached"] for r in runs)
    dist = m["test_distance_cm"]
    cells = [
        name,
        f"{m['ldi']:.1f}",
        f"{m['train_failures']:.1f}",
        f"{m['early_failures']:.1f}",
        f"{m['test_failures']:.1f}",
        "-" if dist is None else f"{dist:.1f}",
        f"{reached}/{routes}",
        f"{np.mean(row['learning_steps']):,.0f}",
        f"{np.mean(row['wall_s']):.1f}",
    ]
    return "| " + " | ".join(cells) + " |"


def meta(args) -> dict:
    """What made the file: every library's version, the machine and the command. The
    engine's rows are bit-reproducible anywhere; the networks' depend on these."""
    import os
    import platform
    import sys

    import gymnasium
    import stable_baselines3

    cpu = platform.processor() or "cpu"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu)
    except OSError:
        pass
    return {
        "command": " ".join(["python", "python/examples/deep_rl.py", *sys.argv[1:]]),
        "sfsl": sfsl.__version__,
        "torch": torch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "machine": f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores, {cpu}",
        "torch_threads": torch.get_num_threads(),
        "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--only", choices=["dqn", "ppo", "engine"], action="append")
    p.add_argument("--out", default="deep-rl.json")
    a = p.parse_args()
    torch.set_num_threads(1)
    only = set(a.only or ["dqn", "ppo", "engine"])
    rows = {}
    if "engine" in only:
        for m in ("fsl", "sfsl", "sfsl-p"):
            rows[m.upper()] = engine(m, a.runs, a.seed)
    for name, make, action in (("DQN", dqn, "discrete"), ("PPO", ppo, "continuous")):
        if name.lower() not in only:
            continue
        for seek_rule in (False, True):
            label = f"{name}, avoidance only" if seek_rule else f"{name}, whole control"
            rows[label] = sfsl.protocol.run_sb3(make, runs=a.runs, seed=a.seed, action=action, seek_rule=seek_rule)
            print(line(label, rows[label]), flush=True)
    with open(a.out, "w") as f:
        json.dump({"_meta": meta(a), **rows}, f, indent=1)
    print("| method | LDI | Failure Rate 1 | first 10 | Failure Rate 2 | distance (cm) | routes reached | learning steps | wall (s) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k, r in rows.items():
        print(line(k, r))
    m = meta(a)
    print(f"torch {m['torch']}, stable-baselines3 {m['stable_baselines3']}, gymnasium {m['gymnasium']}, {m['machine']}")


if __name__ == "__main__":
    main()
