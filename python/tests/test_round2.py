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
    sb3()
    from stable_baselines3.common.env_checker import check_env

    check_env(sfsl.EPuckNavigationEnv(action=action), warn=True)


def test_sb3_idioms_by_id_run_unchanged():
    sb3()
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env("sfsl/EPuckNavigation-v0", n_envs=2, seed=1)
    assert venv.reset().shape == (2, 9)
    model = PPO("MlpPolicy", "sfsl/EPuckNavigation-v0", n_steps=64, batch_size=64, n_epochs=1, seed=1)
    model.learn(128)
    assert model.num_timesteps >= 128


def test_dqn_and_ppo_through_the_adapter():
    sb3()
    import sfsl.sb3
    from stable_baselines3 import DQN, PPO

    venv = sfsl.sb3.make_vec(8, seed=3, action="discrete")
    dqn = DQN("MlpPolicy", venv, learning_starts=200, train_freq=4, buffer_size=5_000, seed=3)
    dqn.learn(2_000)
    assert dqn.num_timesteps >= 2_000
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
    for k in (np.int64(3), np.array([3]), 3):
        e = sfsl.EPuckNavigationEnv(action="discrete")
        e.reset(seed=1)
        e.step(k)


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
    env = gymnasium.make("sfsl/EPuckNavigation-v0")
    env.reset(seed=1)
    sfsl.EPuckNavigationEnv(arena="test-2").reset(seed=1)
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
    for r in row["runs"]:
        assert 10 <= r["ldi"] <= 500 and r["train_failures"] >= 0 and r["test_routes"] == 4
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

    for seek_rule in (False, True):
        want = sfsl.protocol.run(_Straight, runs=1, seed=5, action="discrete", seek_rule=seek_rule)["runs"][0]
        env = _Recorder(sfsl.EPuckNavigationEnv(action="discrete", seek_rule=seek_rule), 5, 500, 10)
        agent = _Straight(5)
        obs, _ = env.reset(seed=123)
        while not env.done:
            obs, _, te, tr, _ = env.step(agent.act(obs))
            if te or tr:
                obs, _ = env.reset()
        got = env.row(10)
        assert got == {k: want[k] for k in got}, seek_rule


def test_run_sb3_trains_and_tests_a_model_under_the_protocol():
    sb3()
    import sfsl.protocol
    from stable_baselines3 import DQN

    row = sfsl.protocol.run_sb3(
        lambda env, s: DQN("MlpPolicy", env, learning_starts=100, buffer_size=2_000, seed=s, exploration_fraction=0.5),
        runs=1,
        seed=2,
        action="discrete",
        max_episodes=3,
    )
    r = row["runs"][0]
    assert r["ldi"] == 3 and r["test_routes"] == 4 and row["learning_steps"][0] >= 3
