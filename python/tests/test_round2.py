"""Round 2 of the Python package (issue 23): Stable-Baselines3 out of the box, Gymnasium's
vector conventions, pickling, bad actions and misuse, the shipped arenas, threads."""

import copy
import os
import pickle
import subprocess
import sys
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.error import ClosedEnvironmentError, ResetNeeded

import sfsl

ROOT = Path(__file__).resolve().parents[2]


def sb3():
    """Stable-Baselines3, which CI installs (missing it there is a failure, not a skip)."""
    if os.environ.get("CI"):
        import stable_baselines3

        return stable_baselines3
    return pytest.importorskip("stable_baselines3")


# ----- SB3 and Gymnasium out of the box -----


@pytest.mark.parametrize("action", ["continuous", "discrete"])
def test_sb3_checker_passes(action):
    """SB3's checker on the default (normalized) forms, every warning an error."""
    import warnings

    sb3()
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(sfsl.EPuckNavigationEnv(action=action), warn=True)


def test_sb3_idioms_by_id_run_unchanged():
    sb3()
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env("sfsl/EPuckNavigation-v0", n_envs=2, seed=1)
    assert venv.reset().shape == (2, 9)
    model = PPO("MlpPolicy", "sfsl/EPuckNavigation-v0", n_steps=64, batch_size=64, n_epochs=1, seed=1)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(128)
    assert model.num_timesteps == 128
    # It trained: the policy's weights moved, and its rollouts held the env's rewards
    # (within Eq. 10's range) and observations (in the normalized space).
    assert any((a != b.detach()).any() for a, b in zip(before, model.policy.parameters()))
    buf = model.rollout_buffer
    assert np.all(np.abs(buf.rewards) <= 1.0) and np.all((buf.observations >= -1.0) & (buf.observations <= 1.0))


def test_dqn_and_ppo_through_the_adapter():
    sb3()
    import sfsl.sb3
    from stable_baselines3 import DQN, PPO

    venv = sfsl.sb3.make_vec(8, seed=3, action="discrete")
    dqn = DQN("MlpPolicy", venv, learning_starts=200, train_freq=4, buffer_size=5_000, seed=3)
    dqn.learn(2_000)
    # SB3 collects train_freq steps of the 8 robots at a time: 63 rounds of 32.
    assert dqn.num_timesteps == 2_016
    # The replay buffer holds the env's transitions (a row per round of the 8 robots):
    # candidates' indices, and Eq. 10's rewards.
    n = dqn.replay_buffer.size()
    assert n == 2_016 // 8
    acts = dqn.replay_buffer.actions[:n]
    assert np.all((acts >= 0) & (acts <= 12)) and len(np.unique(acts)) > 1
    assert np.all(np.abs(dqn.replay_buffer.rewards[:n]) <= 1.0)
    ppo = PPO("MlpPolicy", sfsl.sb3.make_vec(16, seed=4), n_steps=64, batch_size=256, n_epochs=1, seed=4)
    ppo.learn(2_048)
    obs = ppo.get_env().reset()
    actions, _ = ppo.predict(obs, deterministic=True)
    assert actions.shape == (16, 1) and np.all(np.abs(actions) <= 1.0)


def test_the_adapter_reports_ends_as_sb3_reads_them():
    sb3()
    import sfsl.sb3

    venv = sfsl.sb3.make_vec(4, seed=5, monitor=False)
    obs = venv.reset()
    ended = 0
    for _ in range(320):
        obs, rewards, dones, infos = venv.step(np.zeros((4, 1), dtype=np.float32))
        for i in np.flatnonzero(dones):
            ended += 1
            assert infos[i]["terminal_observation"].shape == (9,)
            assert "TimeLimit.truncated" in infos[i] and "failure" in infos[i]
    assert ended >= 4, "300 steps end every episode"


def test_rgb_array_render_draws_the_arena():
    env = sfsl.EPuckNavigationEnv(render_mode="rgb_array")
    env.reset(seed=2)
    img = env.render()
    assert img.shape == (160, 240, 3) and img.dtype == np.uint8
    (x, y, _), _ = env.state()
    r, c = int((80 - y) * 2), int(x * 2)
    assert tuple(img[r, c]) == (40, 90, 200), "the robot is drawn where it is"
    assert tuple(img[0, 0]) == (60, 60, 70), "the wall"


def test_normalized_spaces_are_the_raw_ones_scaled():
    n = sfsl.EPuckNavigationEnv()
    raw = sfsl.EPuckNavigationEnv(normalize=False)
    assert n.observation_space.dtype == np.float32 and n.action_space.high[0] == 1.0
    a, _ = n.reset(seed=7)
    b, _ = raw.reset(seed=7)
    assert np.allclose(a[:8] * 3500.0, b[:8], atol=1e-3) and np.isclose(a[8] * 180.0, b[8], atol=1e-4)
    for _ in range(50):
        a, ra, *_ = n.step(np.array([0.5], dtype=np.float32))
        b, rb, *_ = raw.step(np.array([22.5]))
        assert ra == rb and n.observation_space.contains(a)
    assert n.state() == raw.state()


# ----- Gymnasium's vector conventions -----


def _step_both(native, sync, n, steps, rng, discrete):
    for t in range(steps):
        a = rng.integers(0, 13, size=n) if discrete else rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        got = native.step(a)
        want = sync.step(a)
        for g, w in zip(got[:4], want[:4]):
            assert np.array_equal(g, w), f"step {t}"
        gi, wi = got[4], want[4]
        assert set(gi) == set(wi), f"step {t}: {set(gi) ^ set(wi)}"
        for k in wi:
            if k in ("final_obs",):
                for x, y in zip(gi[k], wi[k]):
                    assert (x is None and y is None) or np.array_equal(x, y)
            elif isinstance(wi[k], dict):
                assert set(gi[k]) == set(wi[k])
                for kk in wi[k]:
                    assert np.array_equal(gi[k][kk], wi[k][kk]), f"step {t} {k}.{kk}"
            else:
                assert np.array_equal(gi[k], wi[k]), f"step {t} {k}"


@pytest.mark.parametrize("discrete", [False, True])
def test_vector_env_is_gymnasiums_sync_vector_env_next_step(discrete):
    n = 4
    action = "discrete" if discrete else "continuous"
    native = gymnasium.make_vec("sfsl/EPuckNavigation-v0", num_envs=n, action=action)
    sync = gymnasium.make_vec("sfsl/EPuckNavigation-v0", num_envs=n, action=action, vectorization_mode="sync")
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"]
    o1, _ = native.reset(seed=9)
    o2, _ = sync.reset(seed=9)
    assert np.array_equal(o1, o2)
    _step_both(native, sync, n, 650, np.random.default_rng(1), discrete)


def test_same_step_vector_env_is_sync_vector_env_same_step():
    from gymnasium.vector import AutoresetMode, SyncVectorEnv

    n = 3
    native = sfsl.EPuckNavigationVectorEnv(n, autoreset_mode="same_step")
    sync = SyncVectorEnv(
        [lambda: gymnasium.make("sfsl/EPuckNavigation-v0") for _ in range(n)], autoreset_mode=AutoresetMode.SAME_STEP
    )
    assert np.array_equal(native.reset(seed=2)[0], sync.reset(seed=2)[0])
    _step_both(native, sync, n, 650, np.random.default_rng(2), False)


def test_normalize_observation_and_episode_statistics_wrap_the_vector_env():
    from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics

    env = RecordEpisodeStatistics(NormalizeObservation(sfsl.EPuckNavigationVectorEnv(8)))
    env.reset(seed=1)
    episodes = 0
    for _ in range(700):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if "episode" in info:
            episodes += int(info["_episode"].sum())
            assert np.all(info["episode"]["l"][info["_episode"]] <= 300)
    assert episodes >= 8


def test_the_spec_says_300_steps():
    assert gymnasium.spec("sfsl/EPuckNavigation-v0").max_episode_steps == sfsl.MAX_EPISODE_STEPS == 300


# ----- pickling -----


@pytest.mark.parametrize("how", ["pickle", "deepcopy", "cloudpickle"])
def test_pickled_envs_go_on_exactly(how):
    if how == "cloudpickle":
        cloudpickle = pytest.importorskip("cloudpickle")
        dup = lambda e: cloudpickle.loads(cloudpickle.dumps(e))  # noqa: E731
    elif how == "pickle":
        dup = lambda e: pickle.loads(pickle.dumps(e))  # noqa: E731
    else:
        dup = copy.deepcopy
    env = sfsl.EPuckNavigationEnv()
    env.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(400):
        _, _, te, tr, _ = env.step(rng.uniform(-1, 1, size=1))
        if te or tr:
            env.reset()
    twin = dup(env)
    assert twin.state() == env.state()
    for _ in range(100):
        a = rng.uniform(-1, 1, size=1)
        x, y = env.step(a), twin.step(a)
        assert np.array_equal(x[0], y[0]) and x[1:4] == y[1:4]
        if x[2] or x[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])
    vec = sfsl.EPuckNavigationVectorEnv(5)
    vec.reset(seed=8)
    for _ in range(120):
        vec.step(rng.uniform(-1, 1, size=(5, 1)))
    vtwin = dup(vec)
    for _ in range(200):
        a = rng.uniform(-1, 1, size=(5, 1))
        x, y = vec.step(a), vtwin.step(a)
        assert all(np.array_equal(p, q) for p, q in zip(x[:4], y[:4]))


def test_close_closes():
    env = sfsl.EPuckNavigationEnv()
    env.reset(seed=1)
    env.close()
    with pytest.raises(ClosedEnvironmentError):
        env.step(np.zeros(1))
    vec = sfsl.EPuckNavigationVectorEnv(2)
    vec.reset(seed=1)
    vec.close()
    with pytest.raises(ClosedEnvironmentError):
        vec.step(np.zeros((2, 1)))


# ----- bad actions and misuse -----


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, None, np.zeros(2), [[0.1]] * 2, "left"])
def test_a_bad_continuous_action_raises(bad):
    env = sfsl.EPuckNavigationEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError):
        env.step(bad)


@pytest.mark.parametrize("bad", [13, -1, 2.0, 2.5, True, None, np.array([1, 2]), "3"])
def test_a_bad_discrete_action_raises(bad):
    env = sfsl.EPuckNavigationEnv(action="discrete")
    env.reset(seed=1)
    with pytest.raises(ValueError):
        env.step(bad)


def test_out_of_range_is_clipped_as_the_box_says():
    a, b = sfsl.EPuckNavigationEnv(), sfsl.EPuckNavigationEnv()
    a.reset(seed=3)
    b.reset(seed=3)
    for _ in range(30):
        a.step(np.array([1000.0]))
        b.step(np.array([1.0]))
    assert a.state() == b.state()
    # A discrete action as a numpy integer, a one-element array or an int: one action.
    states = []
    for k in (np.int64(3), np.array([3]), 3):
        e = sfsl.EPuckNavigationEnv(action="discrete")
        e.reset(seed=1)
        obs, reward, *_ = e.step(k)
        states.append((e.state(), obs.tolist(), reward))
    assert states[0] == states[1] == states[2]
    moved = sfsl.EPuckNavigationEnv(action="discrete")
    moved.reset(seed=1)
    moved.step(4)
    assert moved.state() != states[0][0], "another candidate turns another way"


def test_the_vector_env_checks_the_whole_batch_before_any_robot_moves():
    vec = sfsl.EPuckNavigationVectorEnv(3)
    vec.reset(seed=6)
    twin = copy.deepcopy(vec)
    with pytest.raises(ValueError, match="robot 2"):
        vec.step(np.array([[0.1], [0.2], [np.nan]]))
    good = np.array([[0.1], [0.2], [0.3]])
    x, y = vec.step(good), twin.step(good)
    assert np.array_equal(x[0], y[0]), "no robot moved on the refused batch"
    with pytest.raises(ValueError):
        vec.step(np.zeros((2, 1)))
    dvec = sfsl.EPuckNavigationVectorEnv(3, action="discrete")
    dvec.reset(seed=1)
    with pytest.raises(ValueError, match="robot 1"):
        dvec.step(np.array([0, 13, 1]))
    with pytest.raises(ValueError):
        dvec.step(np.array([0.5, 1.0, 2.0]))
    with pytest.raises(ValueError):
        dvec.step(np.array([0.5, 1, 2], dtype=object))  # no silent truncation to 0


def test_a_step_needs_an_episode():
    env = sfsl.EPuckNavigationEnv()
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(1))
    made = gymnasium.make("sfsl/EPuckNavigation-v0")
    with pytest.raises(ResetNeeded):
        made.step(np.zeros(1))
    with pytest.raises(ResetNeeded):
        sfsl.EPuckNavigationVectorEnv(2).step(np.zeros((2, 1)))
    env.reset(seed=1)
    for _ in range(300):
        _, _, te, tr, _ = env.step(np.zeros(1))
        if te or tr:
            break
    assert te or tr
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(1))
    env.reset()
    env.step(np.zeros(1))


@pytest.mark.parametrize("seed", [-1, 2**64, 2**70, 1.5, "1", True])
def test_a_bad_seed_gets_one_message_on_both_envs(seed):
    messages = []
    for env in (sfsl.EPuckNavigationEnv(), sfsl.EPuckNavigationVectorEnv(2), gymnasium.make("sfsl/EPuckNavigation-v0")):
        with pytest.raises(ValueError) as e:
            env.reset(seed=seed)
        messages.append(str(e.value).split(" (robot")[0])
    assert len(set(messages)) == 1 and "0 .. 2**64 - 1" in messages[0]
    sfsl.EPuckNavigationEnv().reset(seed=2**64 - 1)


# ----- packaging and threads -----


def test_the_shipped_arenas_work_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert sfsl.arenas.path("training").is_file() and "paper-length/test-1" in sfsl.arenas.NAMES
    assert "paper-scale/test-1" in sfsl.arenas.NAMES and "paper-scale/test-2" in sfsl.arenas.NAMES
    env = gymnasium.make("sfsl/EPuckNavigation-v0")
    obs, _ = env.reset(seed=1)
    assert obs.shape == (9,)
    (x, y, _), _ = env.unwrapped.state()
    assert 0 < x < 120 and 0 < y < 80, "a start inside the shipped training arena"
    other = sfsl.EPuckNavigationEnv(arena="test-2")
    other.reset(seed=1)
    assert other.state() != env.unwrapped.state(), "test-2 is another arena: another start"
    with pytest.raises(ValueError, match="shipped arenas are"):
        sfsl.arenas.path("nope")


def test_the_vector_env_gives_the_same_results_on_one_and_two_threads():
    script = (
        "import numpy as np, hashlib, sfsl\n"
        "v = sfsl.EPuckNavigationVectorEnv(256)\n"
        "o, _ = v.reset(seed=5)\n"
        "h = hashlib.sha256(o.tobytes())\n"
        "rng = np.random.default_rng(3)\n"
        "for _ in range(400):\n"
        "    r = v.step(rng.uniform(-1, 1, size=(256, 1)))\n"
        "    for x in r[:4]:\n"
        "        h.update(np.asarray(x).tobytes())\n"
        "print(h.hexdigest())\n"
    )
    out = []
    for threads in ("1", "2"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        out.append(subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True).stdout)
    assert out[0] == out[1] and len(out[0].strip()) == 64


# ----- the paper's protocol for any agent -----


@pytest.mark.parametrize("method", ["fsl", "sfsl"])
def test_the_protocol_gives_the_batchs_numbers_for_the_engines_learner(method):
    import sfsl.protocol

    got = sfsl.protocol.run(lambda s: sfsl.protocol.NativeAgent(method, s), runs=2, seed=1)
    want = sfsl.run_batch(runs=2, seed=1, methods=[method])["methods"][method]
    steps = got.pop("learning_steps")
    assert got == want
    assert len(steps) == 2 and all(n >= 10 for n in steps)


#: A configuration far from the defaults in the protocol's numbers and the learner's.
_CONFIG = """
[protocol]
success_streak = 3
max_episodes = 40
max_steps = 250
early_episodes = 4
[fsl]
alpha0 = 0.7
temperature = 0.001
"""


@pytest.mark.parametrize("method", ["fsl", "sfsl-p"])
def test_the_protocol_gives_the_batchs_row_under_a_non_default_config(method, tmp_path):
    """Python's protocol runs the engine's rule with the configuration's numbers, not
    constants of its own: the same learner and seeds give the batch's row exactly."""
    import sfsl.protocol

    cfg = tmp_path / "c.toml"
    cfg.write_text(_CONFIG)
    got = sfsl.protocol.run(lambda s: sfsl.protocol.NativeAgent(method, s, config=cfg), runs=3, seed=7, config=cfg)
    want = sfsl.run_batch(runs=3, seed=7, methods=[method], config=str(cfg))["methods"][method]
    got.pop("learning_steps")
    assert got == want
    # The configuration's rule holds, not the paper's: a streak of 3, at most 40 episodes.
    for r in got["runs"]:
        assert 3 <= r["ldi"] <= 40
    defaults = sfsl.run_batch(runs=3, seed=7, methods=[method])["methods"][method]
    assert [r["ldi"] for r in got["runs"]] != [r["ldi"] for r in defaults["runs"]]


def test_the_protocols_settings_are_the_engines(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(_CONFIG)
    from sfsl import _sfsl

    assert _sfsl.protocol_settings() == {"max_steps": 300, "max_episodes": 500, "success_streak": 10,
                                         "early_episodes": 10}
    assert _sfsl.protocol_settings(str(cfg)) == {"max_steps": 250, "max_episodes": 40, "success_streak": 3,
                                                 "early_episodes": 4}
    assert _sfsl.Tally(str(cfg)).budget == 40 * 250


class _Straight:
    """A Python agent: straight on, turning right near an obstacle, learning nothing but
    counting what it is given."""

    def __init__(self, seed):
        self.seed, self.learned, self.resets = seed, 0, 0

    def act(self, obs):
        return 12 if max(obs[:8]) > 0.05 else 6

    def learn(self, t):
        assert set(t) == {"obs", "action", "reward", "next_obs", "failure", "terminated", "truncated"}
        self.learned += 1

    def reset(self):
        self.resets += 1


def test_a_python_agent_runs_under_the_protocol():
    import sfsl.protocol

    agents = []

    def make(seed):
        agents.append(_Straight(seed))
        return agents[-1]

    row = sfsl.protocol.run(make, runs=2, seed=3, action="discrete")
    assert [a.seed for a in agents] == [3, 4]
    assert all(a.learned > 0 and a.resets > 0 for a in agents)
    assert [r["seed"] for r in row["runs"]] == [3, 4]
    for a, r in zip(agents, row["runs"]):
        # reset() at every learning episode's start and every test route's: the LDI is
        # the number of episodes the agent was run in.
        assert a.resets == r["ldi"] + 4 and r["test_routes"] == 4
    t = sfsl.protocol.test(_Straight(0), seed=3, action="discrete")
    assert t["test_routes"] == 4 and len(t["routes"]) == 4


def test_an_agents_error_stops_its_run_and_is_raised():
    import sfsl.protocol

    class Broken(_Straight):
        def act(self, obs):
            raise RuntimeError("the agent broke")

    with pytest.raises(RuntimeError, match="the agent broke"):
        sfsl.protocol.run(Broken, runs=1, seed=1, action="discrete")
    with pytest.raises(ValueError, match="integer 0..12"):
        sfsl.protocol.run(lambda s: type("A", (), {"act": lambda self, o: 99})(), runs=1, action="discrete")


def test_training_on_the_env_follows_the_protocol_as_run_does():
    """The recorder run_sb3 trains SB3 through counts the engine's episodes: a fixed agent
    driven through it gives run's LDI and failures."""
    import sfsl.protocol
    from sfsl.protocol import _Recorder

    for seek_rule, config in ((False, None), (True, None), (False, _CONFIG)):
        path = None
        if config is not None:
            path = Path(os.environ.get("TMPDIR", "/tmp")) / f"sfsl-recorder-{os.getpid()}.toml"
            path.write_text(config)
        want = sfsl.protocol.run(_Straight, runs=1, seed=5, action="discrete", seek_rule=seek_rule,
                                 config=path)["runs"][0]
        env = _Recorder(sfsl.EPuckNavigationEnv(action="discrete", seek_rule=seek_rule, config=path), 5,
                        str(path) if path else None)
        agent = _Straight(5)
        obs, _ = env.reset(seed=123)
        while not env.done:
            obs, _, te, tr, _ = env.step(agent.act(obs))
            if te or tr:
                obs, _ = env.reset()
        got = env.row()
        assert set(got) == {"ldi", "train_failures", "early_failures"}
        assert got == {k: want[k] for k in got}, (seek_rule, config)


def test_run_sb3_trains_and_tests_a_model_under_the_protocol():
    sb3()
    import sfsl.protocol
    from stable_baselines3 import DQN

    cfg = Path(os.environ.get("TMPDIR", "/tmp")) / f"sfsl-sb3-{os.getpid()}.toml"
    cfg.write_text("[protocol]\nmax_episodes = 3\n")
    row = sfsl.protocol.run_sb3(
        lambda env, s: DQN("MlpPolicy", env, learning_starts=100, buffer_size=2_000, seed=s, exploration_fraction=0.5),
        runs=1,
        seed=2,
        action="discrete",
        config=cfg,
    )
    r = row["runs"][0]
    assert r["ldi"] == 3 and r["test_routes"] == 4 and row["learning_steps"][0] >= 3
    # The means are the engine's (Table 1's) of the rows.
    assert row["mean"]["ldi"] == 3.0 and row["mean"]["test_failures"] == r["test_failures"]
