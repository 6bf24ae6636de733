"""The paper's protocol (Section 5) for any agent, so a Python learner's numbers stand in
Table 1 beside the engine's::

    import sfsl.protocol
    row = sfsl.protocol.run(lambda run_seed: MyAgent(run_seed), runs=5, seed=1)
    row["mean"]          # LDI, Failure Rate 1, first ten episodes, Failure Rate 2, ...

``run`` trains one agent per run under the batch's protocol: run i has run seed
``seed + i`` and the same episode draws as ``sfsl --batch --seed S`` (starts, goals,
sensor noise), the recovery after a failure, the LDI stopping rule (the configuration's
streak of failure-free episodes that reach the goal, or its episode limit: the engine's
rule, not a copy) and the failures counted;
then the greedy tests on the test arenas. It returns the method's part of the binary's
JSON: ``{"runs": [{"seed", "ldi", "train_failures", "early_failures", "test_failures",
"test_reached", "test_routes", "test_distance_cm", "missed"}, ...], "mean": {...}}``.

An agent is an object with ``act(obs) -> action`` and, optionally, ``learn(transition)``
(a dict: ``obs``, ``action``, ``reward``, ``next_obs``, ``failure``, ``terminated``,
``truncated``), ``reset()`` (at every episode's start) and ``greedy_act(obs)`` (the
tests' policy; ``act`` if absent). Observations and actions are in the form chosen
(``observation``, ``action``, ``normalize``: the environment's). A Stable-Baselines3 model
is an agent too: it acts with ``predict`` (deterministic in the tests) and does not
learn per transition, so under ``run`` it is measured as it is. ``NativeAgent("fsl",
seed)`` is one of the engine's own learners: through ``run`` it gives the batch's
numbers exactly (a test checks it).

``test(policy)`` runs the greedy tests alone.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Optional, Sequence

import gymnasium

from . import _sfsl
from .env import _arena_path

__all__ = ["NativeAgent", "run", "run_sb3", "test"]


def NativeAgent(
    method: str,
    seed: int,
    arena: "Optional[str | os.PathLike[str]]" = None,
    demos: "Optional[str | os.PathLike[str]]" = None,
    config: "Optional[str | os.PathLike[str]]" = None,
    noise: bool = True,
) -> Any:
    """The engine's learner ``method`` (fsl, sfsl, sfsl-p, ...) as a batch run of run seed
    ``seed`` starts it: from the demonstrations file ``demos``, or the supervisor's drive
    that run draws."""
    return _sfsl.NativeAgent(
        method,
        seed,
        arena=_arena_path(arena),
        demos=os.fspath(demos) if demos is not None else None,
        config=os.fspath(config) if config is not None else None,
        noise=noise,
    )


class _Adapter:
    """Any agent as the engine calls it: act, greedy_act, learn, reset."""

    def __init__(self, agent: Any) -> None:
        predict = getattr(agent, "predict", None)
        if not hasattr(agent, "act") and callable(predict):  # a Stable-Baselines3 model
            self._act = lambda o: predict(o, deterministic=False)[0]
            self._greedy = lambda o: predict(o, deterministic=True)[0]
            self._learn = None
        else:
            self._act = agent.act
            self._greedy = getattr(agent, "greedy_act", agent.act)
            self._learn = getattr(agent, "learn", None)
        self._reset = getattr(agent, "reset", None)

    def act(self, obs: Any) -> Any:
        return self._act(obs)

    def greedy_act(self, obs: Any) -> Any:
        return self._greedy(obs)

    def learn(self, t: dict) -> None:
        if self._learn is not None:
            self._learn(t)

    def reset(self) -> None:
        if self._reset is not None:
            self._reset()


def _adapt(agent: Any) -> Any:
    return agent if isinstance(agent, _sfsl.NativeAgent) else _Adapter(agent)


def _tests(test_arenas: Optional[Sequence[Any]]) -> list:
    return [_arena_path(a) for a in (test_arenas if test_arenas is not None else ("test-1", "test-2"))]


def _form(config: Any, noise: bool, observation: str, action: str, normalize: bool, seek_rule: bool) -> dict:
    """The settings and the observation's and action's form, as the engine takes them."""
    return {
        "config": os.fspath(config) if config is not None else None,
        "noise": noise,
        "grouped": observation == "grouped",
        "discrete": action == "discrete",
        "normalize": normalize,
        "seek_rule": seek_rule,
    }


def run(
    make_agent: Callable[[int], Any],
    runs: int = 5,
    seed: int = 1,
    arena: "Optional[str | os.PathLike[str]]" = None,
    test_arenas: Optional[Sequence[Any]] = None,
    config: "Optional[str | os.PathLike[str]]" = None,
    noise: bool = True,
    observation: str = "raw",
    action: str = "continuous",
    normalize: bool = True,
    seek_rule: bool = False,
) -> dict:
    """Table 1's row for the agents ``make_agent(run_seed)`` makes, one per run (see the
    module's doc), and ``learning_steps``: each run's control steps while learning. With
    ``seek_rule`` the agent acts only in the avoidance behaviour (the fixed rule seeks the
    goal), as the paper's learner does. An exception an agent raises stops the run and is
    raised here."""
    text = _sfsl.protocol_run(
        lambda s: _adapt(make_agent(s)),
        runs,
        seed,
        _arena_path(arena),
        _tests(test_arenas),
        **_form(config, noise, observation, action, normalize, seek_rule),
    )
    return json.loads(text)


def test(
    policy: Any,
    seed: int = 1,
    test_arenas: Optional[Sequence[Any]] = None,
    config: "Optional[str | os.PathLike[str]]" = None,
    noise: bool = True,
    observation: str = "raw",
    action: str = "continuous",
    normalize: bool = True,
    seek_rule: bool = False,
) -> dict:
    """The greedy tests alone of ``policy`` (an agent's ``greedy_act``, or an SB3 model's
    deterministic ``predict``) on the test arenas with run seed ``seed``:
    ``{"test_failures", "test_reached", "test_routes", "test_distance_cm", "routes"}``."""
    text = _sfsl.protocol_test(
        _Adapter(policy),
        seed,
        _tests(test_arenas),
        **_form(config, noise, observation, action, normalize, seek_rule),
    )
    return json.loads(text)


class _Recorder(gymnasium.Wrapper):
    """The protocol around an environment an outside library trains on: episode k is the
    run seed's episode k (the first reset seeds it, later ones go on), and the engine's
    bookkeeping (``_sfsl.Tally``) counts the episodes' steps, failures and goals until its
    LDI stopping rule holds."""

    def __init__(self, env: Any, run_seed: int, config: Any = None) -> None:
        super().__init__(env)
        self.run_seed = run_seed
        self.tally = _sfsl.Tally(config=config)
        self.steps = 0
        self._started = False
        self._ep = [0, 0]

    @property
    def done(self) -> bool:
        return self.tally.over

    def reset(self, *, seed: Any = None, options: Any = None):
        obs, info = self.env.reset(seed=None if self._started else self.run_seed)
        self._started = True
        self._ep = [0, 0]
        return obs, info

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not self.tally.over:
            self.steps += 1
            self._ep[0] += 1
            if info["failure"]:
                self._ep[1] += 1
                self.tally.failure()
            if terminated or truncated:
                self.tally.end_episode(self._ep[0], self._ep[1], bool(terminated))
        return obs, reward, terminated, truncated, info

    def row(self) -> dict:
        return dict(self.tally.row())


def run_sb3(
    make_model: Callable[[Any, int], Any],
    runs: int = 5,
    seed: int = 1,
    arena: "Optional[str | os.PathLike[str]]" = None,
    test_arenas: Optional[Sequence[Any]] = None,
    observation: str = "raw",
    action: str = "continuous",
    normalize: bool = True,
    seek_rule: bool = False,
    config: "Optional[str | os.PathLike[str]]" = None,
    noise: bool = True,
) -> dict:
    """The protocol for a Stable-Baselines3 model (or any learner that trains on a
    Gymnasium env with a callback): ``make_model(env, run_seed)`` builds it on the env of
    the run (the configuration ``config``: its world and its protocol); it trains with
    ``model.learn`` until the engine's LDI stopping rule holds (the configuration's streak
    of failure-free episodes that reach the goal, or its episode limit), on the run seed's
    episodes; then the greedy tests of its deterministic ``predict``. Returns
    ``{"runs": [...], "mean": {...}, "learning_steps": [...], "wall_s": [...]}`` with the
    rows of ``run`` (the same episode draws, recovery and counts)."""
    import time

    from stable_baselines3.common.callbacks import BaseCallback

    class _Stop(BaseCallback):
        def __init__(self, rec: _Recorder) -> None:
            super().__init__()
            self.rec = rec

        def _on_step(self) -> bool:
            return not self.rec.done

    from .env import EPuckNavigationEnv

    rows, steps, wall = [], [], []
    for i in range(runs):
        s = (seed + i) % 2**64
        t0 = time.perf_counter()
        env = EPuckNavigationEnv(arena=arena, observation=observation, action=action, normalize=normalize,
                                 seek_rule=seek_rule, config=config, noise=noise)
        cfg = os.fspath(config) if config is not None else None
        rec = _Recorder(env, s, cfg)
        model = make_model(rec, s)
        model.learn(total_timesteps=rec.tally.budget + 1, callback=_Stop(rec))
        t = test(model, seed=s, test_arenas=test_arenas, config=config, noise=noise, observation=observation,
                 action=action, normalize=normalize, seek_rule=seek_rule)
        wall.append(time.perf_counter() - t0)
        t.pop("routes")
        rows.append({"seed": s, **rec.row(), **t})
        steps.append(rec.steps)
    return {"runs": rows, "mean": json.loads(_sfsl.table_means(json.dumps(rows))), "learning_steps": steps,
            "wall_s": wall}
