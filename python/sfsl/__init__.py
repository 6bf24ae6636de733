"""sfsl: the e-puck navigation task of "Supervised Fuzzy Reinforcement Learning for Robot
Navigation" as a Gymnasium environment, simulated in Rust.

    import gymnasium, sfsl
    env = gymnasium.make("sfsl/EPuckNavigation-v0")            # the shipped training arena
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Importing the package registers ``sfsl/EPuckNavigation-v0`` (``max_episode_steps`` the
engine's step limit, ``MAX_EPISODE_STEPS``).
``sfsl.arenas`` has the shipped arenas, ``sfsl.sb3`` Stable-Baselines3's vector env (SB3
an optional dependency), ``Controller`` runs a controller saved by the workbench or the
batch, ``run_batch`` returns Table 1.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence

import gymnasium

from . import _sfsl, arenas
from .env import _arena_path
from .env import CANDIDATES, MAX_EPISODE_STEPS, MAX_ROTATION_DEG, EPuckNavigationEnv, EPuckNavigationVectorEnv

__all__ = [
    "CANDIDATES",
    "MAX_EPISODE_STEPS",
    "MAX_ROTATION_DEG",
    "arenas",
    "Controller",
    "EPuckNavigationEnv",
    "EPuckNavigationVectorEnv",
    "run_batch",
]

__version__ = _sfsl.build["version"]


class Controller:
    """A controller file (``sfsl --batch --out DIR`` writes them under DIR/controllers/,
    ``s`` in the workbench under controllers/): its greedy rotation for an observation."""

    def __init__(self, native: Any) -> None:
        self._native = native

    @classmethod
    def load(cls, path: "str | os.PathLike[str]") -> "Controller":
        """Reads and checks a controller file; a bad file raises ValueError naming it."""
        return cls(_sfsl.NativeController.load(os.fspath(path)))

    @property
    def method(self) -> str:
        """The method that learned it (sfsl, fsl, lse, ...)."""
        return self._native.method

    def act(self, obs: Sequence[float]) -> float:
        """The rotation in degrees (positive clockwise) for the raw observation: eight IR
        values (0..3500) and the goal angle theta in degrees."""
        return self._native.act([float(v) for v in obs])


def run_batch(
    runs: int = 30,
    seed: int = 1,
    methods: Optional[Sequence[str]] = None,
    arena: "Optional[str | os.PathLike[str]]" = None,
    test_arenas: "Optional[Sequence[str | os.PathLike[str]]]" = None,
    demos: "Optional[str | os.PathLike[str]]" = None,
    config: "Optional[str | os.PathLike[str]]" = None,
    noise: bool = True,
) -> dict:
    """The paper's experiment, as ``sfsl --batch --json`` writes it: ``{"seed", "runs",
    "methods": {name: {"runs": [...], "mean": {...}}}}``, the same numbers as the binary.
    Arenas are shipped names (``sfsl.arenas.NAMES``) or files; by default the shipped
    training arena and test-1 and test-2."""
    text = _sfsl.run_batch_json(
        runs=runs,
        seed=seed,
        methods=list(methods) if methods is not None else None,
        arena=_arena_path(arena),
        test_arenas=[_arena_path(a) for a in (test_arenas if test_arenas is not None else ("test-1", "test-2"))],
        demos=os.fspath(demos) if demos is not None else None,
        config=os.fspath(config) if config is not None else None,
        noise=noise,
    )
    return json.loads(text)


gymnasium.register(
    id="sfsl/EPuckNavigation-v0",
    # A function that gives the env the step limit make() was given (sfsl.env._registered).
    entry_point="sfsl.env:_registered",
    vector_entry_point="sfsl.env:EPuckNavigationVectorEnv",
    max_episode_steps=MAX_EPISODE_STEPS,
    # The env checks what these wrappers check, in Rust and at every step: actions (a
    # ValueError), the order of reset and step (ResetNeeded), and its spaces are tested
    # with Gymnasium's and SB3's checkers. Without them a step through make() is about
    # 1.2x as fast (docs/python.md).
    order_enforce=False,
    disable_env_checker=True,
)
