"""The Python package against the engine: Gymnasium's checker, the same trajectory as
Rust for the same seed (python/tests/fixture.json, made by tests/python_fixture.rs), the
vector env against single envs, controllers, the batch, and errors."""

import json
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sfsl

ROOT = Path(__file__).resolve().parents[2]
TRAINING = str(ROOT / "arenas" / "training.toml")
FIXTURE = json.loads((Path(__file__).parent / "fixture.json").read_text())


@pytest.mark.parametrize("observation", ["raw", "grouped"])
@pytest.mark.parametrize("action", ["continuous", "discrete"])
def test_gymnasium_checker_passes(observation, action):
    """Gymnasium's checker with its warnings as errors. The one warning let through is the
    raw continuous form's, whose action space is the paper's ±45° by design (the
    normalized form, the default, is the one the warning recommends)."""
    import warnings

    for normalize in (True, False):
        env = sfsl.EPuckNavigationEnv(arena=TRAINING, observation=observation, action=action, normalize=normalize)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            if action == "continuous" and not normalize:
                warnings.filterwarnings("ignore", message=".*symmetric and normalized space.*")
            check_env(env, skip_render_check=True)
    assert env.observation_space.shape == ((9,) if observation == "raw" else (4,))


def test_registered_and_made_through_gymnasium():
    env = gymnasium.make("sfsl/EPuckNavigation-v0", arena=TRAINING)
    obs, info = env.reset(seed=3)
    assert obs.shape == (9,) and set(info) == {"seed", "episode_number", "start", "goal"} and info["seed"] == 3
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert set(info) == {"failure", "contact", "behaviour", "distance_cm"}
    assert env.spec.max_episode_steps == 300  # as the env truncates itself


def test_same_seed_same_trajectory_as_rust():
    ep = FIXTURE["episode"]
    env = sfsl.EPuckNavigationEnv(arena=TRAINING, normalize=False)
    obs, _ = env.reset(seed=ep["seed"])
    assert obs.tolist() == ep["observations"][0]
    for k, a in enumerate(ep["actions"]):
        obs, reward, terminated, truncated, info = env.step(np.array([a]))
        assert obs.tolist() == ep["observations"][k + 1], f"step {k}"
        assert reward == ep["rewards"][k]
        assert info["failure"] == ep["failures"][k]
    assert terminated or truncated
    assert any(ep["failures"]), "the fixture should exercise the recovery"


def _scaled(row):
    """A raw observation row as the normalized space holds it (the engine's scaling)."""
    r = np.asarray(row, dtype=np.float64)
    return np.concatenate([r[:-1] / sfsl.env._IR_MAX, r[-1:] / 180.0]).astype(np.float32)


@pytest.mark.parametrize("action", ["continuous", "discrete"])
@pytest.mark.parametrize("normalize", [False, True])
@pytest.mark.parametrize("k", range(3))
def test_every_form_steps_as_rust_does(action, normalize, k):
    """Three run seeds of the fixture (a truncated episode with failures, one that reaches
    the goal, another truncated one), each given in every action form: the observation,
    reward, failure, terminated and truncated of every step are the engine's."""
    ep = FIXTURE["episodes"][k]
    env = sfsl.EPuckNavigationEnv(arena=TRAINING, action=action, normalize=normalize)
    obs, _ = env.reset(seed=ep["seed"])
    want = (lambda r: _scaled(r)) if normalize else (lambda r: np.asarray(r, dtype=np.float64))
    assert obs.dtype == (np.float32 if normalize else np.float64)
    assert np.array_equal(obs, want(ep["observations"][0]))
    for step, j in enumerate(ep["candidates"]):
        deg = float(sfsl.CANDIDATES[j])
        a = j if action == "discrete" else np.array([deg / 45.0 if normalize else deg])
        obs, reward, terminated, truncated, info = env.step(a)
        where = f"seed {ep['seed']} step {step}"
        assert np.array_equal(obs, want(ep["observations"][step + 1])), where
        assert reward == ep["rewards"][step], where
        assert info["failure"] == ep["failures"][step], where
        assert (terminated, truncated) == (ep["terminated"][step], ep["truncated"][step]), where
    assert terminated or truncated
    ends = {(any(e["terminated"]), any(e["truncated"])) for e in FIXTURE["episodes"]}
    assert ends == {(True, False), (False, True)}, "the fixture ends one way and the other"


def test_seeding_is_deterministic_and_episodes_follow():
    a = sfsl.EPuckNavigationEnv(arena=TRAINING)
    b = sfsl.EPuckNavigationEnv(arena=TRAINING)
    first, _ = a.reset(seed=11)
    assert np.array_equal(first, b.reset(seed=11)[0])
    assert a.state() == b.state()
    second, _ = a.reset()
    assert a.state() != b.state()
    second_b, _ = b.reset()
    assert a.state() == b.state() and np.array_equal(second, second_b)


def test_vector_env_steps_like_single_envs():
    n = 5
    vec = sfsl.EPuckNavigationVectorEnv(num_envs=n, arena=TRAINING, action="discrete", autoreset_mode="same_step")
    singles = [sfsl.EPuckNavigationEnv(arena=TRAINING, action="discrete") for _ in range(n)]
    obs, _ = vec.reset(seed=20)
    for i, s in enumerate(singles):
        assert np.array_equal(obs[i], s.reset(seed=20 + i)[0])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(700):
        actions = rng.integers(0, 13, size=n)
        obs, rewards, terminated, truncated, info = vec.step(actions)
        for i, s in enumerate(singles):
            o, r, te, tr, inf = s.step(int(actions[i]))
            assert r == rewards[i] and te == terminated[i] and tr == truncated[i]
            where = info["final_info"] if (te or tr) else info
            assert where["_failure"][i] and inf["failure"] == where["failure"][i]
            if te or tr:
                ended += 1
                assert np.array_equal(info["final_obs"][i], o)
                o, _ = s.reset()
            assert np.array_equal(obs[i], o)
    assert ended >= n, "every robot should have ended an episode (300 steps at most)"


def test_controller_acts_as_the_rust_controller(tmp_path):
    c = FIXTURE["controller"]
    path = tmp_path / "sfsl-seed3.toml"
    path.write_text(c["toml"])
    ctl = sfsl.Controller.load(path)
    assert ctl.method == "sfsl"
    for obs, want in zip(c["probes"], c["greedy"]):
        assert ctl.act(obs) == want
    with pytest.raises(ValueError, match="act needs 9"):
        ctl.act([0.0] * 3)


def test_run_batch_returns_the_binarys_numbers():
    b = FIXTURE["batch"]
    got = sfsl.run_batch(runs=b["runs"], seed=b["seed"], methods=b["methods"], arena=TRAINING)
    assert got == b["json"]


def test_errors_arrive_as_value_errors_naming_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [1.0]\n")
    with pytest.raises(ValueError, match=r"bad\.toml:3"):
        sfsl.EPuckNavigationEnv(arena=bad)
    with pytest.raises(ValueError, match="no such file|cannot read|not found"):
        sfsl.EPuckNavigationEnv(arena=tmp_path / "missing.toml")
    with pytest.raises(ValueError):
        sfsl.Controller.load(bad)
    with pytest.raises(ValueError, match="unknown method|not a method"):
        sfsl.run_batch(runs=1, methods=["nope"], arena=TRAINING)
    env = sfsl.EPuckNavigationEnv(arena=TRAINING, action="discrete")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="integer 0..12"):
        env.step(13)


def test_ansi_render_draws_the_arena():
    env = sfsl.EPuckNavigationEnv(arena=TRAINING, render_mode="ansi")
    env.reset(seed=2)
    text = env.render()
    lines = text.splitlines()
    assert lines[0].startswith("#####") and "G" in text
    assert len(lines) >= 20


def test_make_vec_gives_the_native_vector_env():
    vec = gymnasium.make_vec("sfsl/EPuckNavigation-v0", num_envs=3, arena=TRAINING)
    assert isinstance(vec, sfsl.EPuckNavigationVectorEnv)
    obs, _ = vec.reset(seed=4)
    assert obs.shape == (3, 9) and vec.action_space.shape == (3, 1) and obs.dtype == np.float32
    obs, rewards, terminated, truncated, info = vec.step(vec.action_space.sample())
    assert rewards.shape == (3,) and info["failure"].dtype == bool
