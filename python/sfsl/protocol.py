"""The paper's protocol (Section 5) for any agent, so a Python learner's numbers stand in
Table 1 beside the engine's::

    import sfsl.protocol
    row = sfsl.protocol.run(lambda run_seed: MyAgent(run_seed), runs=5, seed=1)
    row["mean"]          # LDI, Failure Rate 1, first ten episodes, Failure Rate 2, ...

``run`` trains one agent per run under the batch's protocol: run i has run seed
``seed + i`` and the same episode draws as ``sfsl --batch --seed S`` (starts, goals,
sensor noise), the recovery after a failure, the LDI stopping rule (ten failure-free
episodes in a row that reach the goal, at most 500 episodes) and the failures counted;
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

from . import _sfsl
from .env import _arena_path

__all__ = ["NativeAgent", "run", "test"]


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


def _form(config: Any, noise: bool, observation: str, action: str, normalize: bool) -> dict:
    """The settings and the observation's and action's form, as the engine takes them."""
    return {
        "config": os.fspath(config) if config is not None else None,
        "noise": noise,
        "grouped": observation == "grouped",
        "discrete": action == "discrete",
        "normalize": normalize,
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
) -> dict:
    """Table 1's row for the agents ``make_agent(run_seed)`` makes, one per run (see the
    module's doc). An exception an agent raises stops the run and is raised here."""
    text = _sfsl.protocol_run(
        lambda s: _adapt(make_agent(s)),
        runs,
        seed,
        _arena_path(arena),
        _tests(test_arenas),
        **_form(config, noise, observation, action, normalize),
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
) -> dict:
    """The greedy tests alone of ``policy`` (an agent's ``greedy_act``, or an SB3 model's
    deterministic ``predict``) on the test arenas with run seed ``seed``:
    ``{"test_failures", "test_reached", "test_routes", "test_distance_cm", "routes"}``."""
    text = _sfsl.protocol_test(
        _Adapter(policy),
        seed,
        _tests(test_arenas),
        **_form(config, noise, observation, action, normalize),
    )
    return json.loads(text)
