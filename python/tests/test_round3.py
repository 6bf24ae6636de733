"""Issue 33: every keyword used or refused by name, success that SB3 can see, step limits
above the protocol's, the vector env's rendering, and the messages of bad arguments."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit

import sfsl

ID = "sfsl/EPuckNavigation-v0"


def _episode(env, action):
    """Steps `env` to the end of its episode with `action`; the last step's result and
    the number of steps."""
    n = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(action)
        n += 1
        if terminated or truncated:
            return terminated, truncated, info, n


# ----- keywords: used, or refused with their name -----


def test_the_vector_env_has_the_seek_rule_of_the_single_env():
    n = 4
    ruled = gymnasium.make_vec(ID, num_envs=n, seek_rule=True, action="discrete")
    sync = gymnasium.make_vec(ID, num_envs=n, vectorization_mode="sync", seek_rule=True, action="discrete")
    free = sfsl.EPuckNavigationVectorEnv(n, seek_rule=False, action="discrete")
    assert isinstance(ruled, sfsl.EPuckNavigationVectorEnv)
    a, b, c = ruled.reset(seed=5)[0], sync.reset(seed=5)[0], free.reset(seed=5)[0]
    rng = np.random.default_rng(0)
    differ = False
    for t in range(400):
        act = rng.integers(0, 13, size=n)
        a, ra, ta, ua, _ = ruled.step(act)
        b, rb, tb, ub, _ = sync.step(act)
        c, *_ = free.step(act)
        assert np.array_equal(a, b) and np.array_equal(ra, rb), f"step {t}: the single envs' seek rule"
        assert np.array_equal(ta, tb) and np.array_equal(ua, ub), f"step {t}"
        differ |= not np.array_equal(a, c)
    assert differ, "seek_rule=True stepped exactly as seek_rule=False"


@pytest.mark.parametrize(
    "make",
    [
        lambda: sfsl.EPuckNavigationVectorEnv(2, foo=1),
        lambda: sfsl.EPuckNavigationEnv(foo=1),
        lambda: gymnasium.make(ID, foo=1),
        lambda: gymnasium.make_vec(ID, num_envs=2, foo=1),
        lambda: gymnasium.make_vec(ID, num_envs=2, vectorization_mode="sync", foo=1),
    ],
)
def test_an_unknown_keyword_is_refused_by_name(make):
    with pytest.raises(TypeError, match="foo"):
        make()


def test_sb3_make_vec_refuses_a_typo_by_name():
    pytest.importorskip("stable_baselines3")
    import sfsl.sb3

    with pytest.raises(TypeError, match="typo_kw"):
        sfsl.sb3.make_vec(2, typo_kw=1)
    # Every keyword it documents reaches the env.
    venv = sfsl.sb3.make_vec(2, seed=1, seek_rule=True, max_episode_steps=50, monitor=False)
    assert venv.venv.max_episode_steps == 50 and venv.venv._args["seek_rule"] is True


@pytest.mark.parametrize("env", [lambda: sfsl.EPuckNavigationEnv(), lambda: sfsl.EPuckNavigationVectorEnv(2)])
def test_reset_options_are_refused_by_name(env):
    e = env()
    with pytest.raises(ValueError, match="no options, got 'start'"):
        e.reset(seed=1, options={"start": (10, 10)})
    e.reset(seed=1, options={})
    e.reset(seed=1, options=None)


# ----- success, end reasons, reset info -----


def test_an_episode_says_how_it_ended_and_where_it_started():
    env = sfsl.EPuckNavigationEnv(seek_rule=True, action="discrete")
    seen = set()
    for seed in range(1, 8):
        obs, info = env.reset(seed=seed)
        (x, y, h), goal = env.state()
        assert info["seed"] == seed and info["episode_number"] == 1
        assert np.allclose(info["start"], (x, y, h)) and np.allclose(info["goal"], goal)
        steps = 0
        while True:
            obs, reward, terminated, truncated, info = env.step(6)
            steps += 1
            if terminated or truncated:
                break
            assert "is_success" not in info and "end" not in info
        assert info["end"] == ("goal" if terminated else "time limit")
        assert info["is_success"] == (terminated and info["episode_failures"] == 0)
        seen.add((info["end"], info["is_success"]))
        _, nxt = env.reset()
        assert nxt["seed"] == seed and nxt["episode_number"] == 2
    # The seven seeds cover a clean goal, a goal after failures, and the time limit.
    assert seen == {("goal", True), ("goal", False), ("time limit", False)}, seen


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_the_vector_env_reports_ends_and_starts_where_sync_vector_env_does(mode):
    vec = sfsl.EPuckNavigationVectorEnv(3, seek_rule=True, action="discrete", autoreset_mode=mode)
    _, info = vec.reset(seed=1)
    assert info["seed"].tolist() == [1, 2, 3] and info["start"].shape == (3, 3) and info["goal"].shape == (3, 2)
    ends = starts = 0
    for _ in range(700):
        _, _, terminated, truncated, info = vec.step(np.full(3, 6))
        where = info.get("final_info", {}) if mode == "same_step" else info
        done = terminated | truncated
        if done.any():
            assert np.array_equal(where["_is_success"], done)
            for i in np.flatnonzero(done):
                assert where["end"][i] == ("goal" if terminated[i] else "time limit")
                assert where["is_success"][i] == (terminated[i] and where["episode_failures"][i] == 0)
            ends += int(done.sum())
        if "_episode_number" in info:
            starts += int(info["_episode_number"].sum())
            assert np.all(info["episode_number"][info["_episode_number"]] >= 2)
    assert ends >= 6 and starts >= 3, (ends, starts)


def test_eval_callback_records_a_success_rate(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.env_util import make_vec_env

    import sfsl.sb3

    for eval_env in (
        sfsl.sb3.make_vec(2, seed=3, seek_rule=True),
        make_vec_env(ID, n_envs=2, seed=3, env_kwargs={"seek_rule": True}),
    ):
        model = PPO("MlpPolicy", sfsl.sb3.make_vec(2, seed=1, seek_rule=True), n_steps=64, batch_size=64, seed=1)
        log = tmp_path / type(eval_env).__name__
        cb = EvalCallback(eval_env, n_eval_episodes=4, eval_freq=64, log_path=str(log), deterministic=True, verbose=0)
        model.learn(256, callback=cb)
        assert len(cb.evaluations_successes) >= 1, type(eval_env)
        assert all(len(s) == 4 for s in cb.evaluations_successes), cb.evaluations_successes
        assert all(isinstance(v, (bool, np.bool_)) for s in cb.evaluations_successes for v in s)
        # And it is saved beside the returns, as SB3 saves a success rate.
        assert "successes" in np.load(str(log / "evaluations.npz"))


# ----- step limits -----


def test_make_honours_a_step_limit_above_the_protocols():
    made = gymnasium.make(ID, max_episode_steps=1000, action="discrete")
    assert made.unwrapped.max_episode_steps == 1000
    made.reset(seed=1)
    terminated, truncated, info, n = _episode(made, 6)
    assert (terminated, truncated, n, info["end"]) == (False, True, 1000, "time limit")
    # The registered default and -1 (no TimeLimit) keep the protocol's 300.
    assert gymnasium.make(ID).unwrapped.max_episode_steps == sfsl.MAX_EPISODE_STEPS == 300
    assert gymnasium.make(ID, max_episode_steps=-1).unwrapped.max_episode_steps == 300
    # A limit of one's own: the constructor's, under a TimeLimit of the same.
    own = TimeLimit(sfsl.EPuckNavigationEnv(max_episode_steps=1000, action="discrete"), 1000)
    own.reset(seed=1)
    assert _episode(own, 6)[3] == 1000
    # A shorter limit than the protocol's too.
    short = gymnasium.make(ID, max_episode_steps=40)
    short.reset(seed=1)
    assert _episode(short, np.zeros(1, dtype=np.float32))[2]["end"] == "time limit"


@pytest.mark.parametrize("mode", ["vector_entry_point", "sync"])
def test_make_vec_honours_a_step_limit(mode):
    vec = gymnasium.make_vec(ID, num_envs=2, vectorization_mode=mode, max_episode_steps=450, action="discrete")
    vec.reset(seed=1)
    reached = np.zeros(2, dtype=bool)
    for t in range(1, 451):
        _, _, terminated, truncated, _ = vec.step(np.full(2, 6))
        reached |= terminated
        if t < 450:
            assert not truncated.any(), f"truncated at step {t}"
    # Step 450 ends every episode that has run from the start (a robot that reached the
    # goal on the way started again).
    assert truncated.any() and np.all(truncated | reached), (truncated, reached)


@pytest.mark.parametrize(
    "bad, said",
    [
        (0, "max_episode_steps=0: protocol.max_steps must be within [1, 1e6]"),
        (-5, "max_episode_steps=-5: protocol.max_steps must be within [1, 1e6]"),
        (1_000_001, "max_episode_steps=1000001: protocol.max_steps must be within [1, 1e6]"),
        (2.5, "max_episode_steps is an integer (or None), got 2.5"),
        (True, "max_episode_steps is an integer (or None), got True"),
        ("300", "max_episode_steps is an integer (or None), got '300'"),
    ],
)
def test_a_bad_step_limit_is_refused(bad, said):
    """The range is the configuration's `protocol.max_steps` (checked in Rust, once)."""
    import re

    with pytest.raises(ValueError, match=re.escape(said)):
        sfsl.EPuckNavigationEnv(max_episode_steps=bad)
    with pytest.raises(ValueError, match=re.escape(said)):
        sfsl.EPuckNavigationVectorEnv(2, max_episode_steps=bad)


# ----- rendering and messages -----


def test_the_vector_env_renders_a_grid_of_robots():
    vec = sfsl.EPuckNavigationVectorEnv(6, render_mode="rgb_array")
    vec.reset(seed=2)
    img = vec.render()
    assert img.shape == (2 * 160 + 4, 4 * 240 + 3 * 4, 3) and img.dtype == np.uint8
    one = sfsl.EPuckNavigationEnv(render_mode="rgb_array")
    for i in (0, 5):
        one.reset(seed=2 + i)
        r, c = divmod(i, 4)
        tile = img[r * 164 : r * 164 + 160, c * 244 : c * 244 + 240]
        assert np.array_equal(tile, one.render()), f"robot {i} is its own single env's picture"
    text = sfsl.EPuckNavigationVectorEnv(2, render_mode="ansi")
    text.reset(seed=1)
    assert text.render().splitlines()[0].startswith("#####")
    with pytest.raises(ValueError, match="render_mode"):
        sfsl.EPuckNavigationVectorEnv(2, render_mode="human")


def test_a_mistyped_arena_lists_the_shipped_names():
    with pytest.raises(ValueError, match=r"'trainig': no such file, and not a shipped arena.*training"):
        sfsl.EPuckNavigationEnv(arena="trainig")
    with pytest.raises(ValueError, match="sfsl.arenas.NAMES"):
        sfsl.EPuckNavigationVectorEnv(2, arena="test-9")


@pytest.mark.parametrize(
    "bad, said",
    [
        (-1, "num_envs is an integer 1 .. 1000000, got -1"),
        (0, "num_envs is an integer 1 .. 1000000, got 0"),
        (1_000_001, "num_envs is an integer 1 .. 1000000, got 1000001"),
        (2.0, "num_envs is an integer, got 2.0"),
        ("4", "num_envs is an integer, got '4'"),
        (None, "num_envs is an integer, got None"),
    ],
)
def test_a_bad_num_envs_gets_its_own_message(bad, said):
    import re

    with pytest.raises(ValueError, match=re.escape(said)):
        sfsl.EPuckNavigationVectorEnv(bad)


# ----- the parallel step -----


def test_the_parallel_step_is_the_same_on_any_number_of_threads():
    """1,024 robots (pieces shared by the caller and its helpers) in same-step mode, the
    observations, rewards, ends and every info array hashed: equal at 1, 2, 3 and 7
    threads."""
    import os
    import subprocess
    import sys

    script = (
        "import numpy as np, hashlib, sfsl\n"
        "v = sfsl.EPuckNavigationVectorEnv(1024, autoreset_mode='same_step')\n"
        "o, info = v.reset(seed=11)\n"
        "h = hashlib.sha256(o.tobytes())\n"
        "rng = np.random.default_rng(4)\n"
        "def add(d):\n"
        "    for k in sorted(d):\n"
        "        x = d[k]\n"
        "        if isinstance(x, dict):\n"
        "            add(x)\n"
        "        elif k != 'final_obs':\n"
        "            h.update(k.encode()); h.update(repr(np.asarray(x).tolist()).encode())\n"
        "for _ in range(320):\n"
        "    r = v.step(rng.uniform(-1, 1, size=(1024, 1)).astype(np.float32))\n"
        "    for x in r[:4]:\n"
        "        h.update(np.asarray(x).tobytes())\n"
        "    add(r[4])\n"
        "print(h.hexdigest())\n"
    )
    out = set()
    for threads in ("1", "2", "3", "7"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        out.add(run.stdout.strip())
    assert len(out) == 1 and len(out.pop()) == 64


def test_the_reward_is_the_change_of_heading_error_not_progress():
    """The docs' sentence: away from the goal and obstacles the reward is the change of
    |theta| (radians) over 100, less 0.05 when it does not shrink; so an episode that
    reaches the goal with no failure can still have a negative return."""
    env = sfsl.EPuckNavigationEnv(seek_rule=True, action="discrete", normalize=False)
    negative_success = False
    checked = 0
    for seed in range(1, 8):
        obs, _ = env.reset(seed=seed)
        total = 0.0
        while True:
            before = obs[8]
            obs, reward, terminated, truncated, info = env.step(6)
            total += reward
            if not (info["failure"] or terminated or reward == -0.5):
                d = np.radians(abs(before) - abs(obs[8]))
                assert reward == pytest.approx(d / 100 + (-0.05 if d <= 0 else 0.0), abs=1e-12)
                checked += 1
            if terminated or truncated:
                break
        negative_success |= info["is_success"] and total < 0
    assert checked > 500
    assert negative_success, "no successful episode with a negative return in seven seeds"


def test_the_deep_rl_evidence_records_every_version_and_the_machine():
    pytest.importorskip("torch")
    pytest.importorskip("stable_baselines3")
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[1] / "examples" / "deep_rl.py"
    spec = importlib.util.spec_from_file_location("deep_rl", path)
    deep_rl = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(deep_rl)
    m = deep_rl.meta(None)
    import stable_baselines3
    import torch

    assert m["torch"] == torch.__version__ and m["stable_baselines3"] == stable_baselines3.__version__
    assert m["gymnasium"] == gymnasium.__version__ and m["sfsl"] == sfsl.__version__
    assert m["numpy"] == np.__version__ and "cores" in m["machine"] and m["python"]
