"""sfsl: the e-puck navigation task of "Supervised Fuzzy Reinforcement Learning for Robot
Navigation" as a Gymnasium environment, simulated in Rust.

    import gymnasium, sfsl
    env = gymnasium.make("sfsl/EPuckNavigation-v0", arena="arenas/training.toml")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Importing the package registers ``sfsl/EPuckNavigation-v0``. ``Controller`` runs a
controller saved by the workbench or the batch; ``run_batch`` returns Table 1.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence

import gymnasium

from . import _sfsl
from .env import CANDIDATES, MAX_ROTATION_DEG, EPuckNavigationEnv, EPuckNavigationVectorEnv

__all__ = [
    "CANDIDATES",
    "MAX_ROTATION_DEG",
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
    Relative paths are read from the working directory, then from the source checkout."""
    text = _sfsl.run_batch_json(
        runs=runs,
        seed=seed,
        methods=list(methods) if methods is not None else None,
        arena=os.fspath(arena) if arena is not None else None,
        test_arenas=[os.fspath(a) for a in test_arenas] if test_arenas is not None else None,
        demos=os.fspath(demos) if demos is not None else None,
        config=os.fspath(config) if config is not None else None,
        noise=noise,
    )
    return json.loads(text)


gymnasium.register(
    id="sfsl/EPuckNavigation-v0",
    entry_point="sfsl.env:EPuckNavigationEnv",
    vector_entry_point="sfsl.env:EPuckNavigationVectorEnv",
)
