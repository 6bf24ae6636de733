"""The Gymnasium classes around the native environment (``sfsl._sfsl``)."""

from __future__ import annotations

import os
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

try:  # gymnasium >= 1.1 names the autoreset modes
    from gymnasium.vector import AutoresetMode

    _SAME_STEP: Any = AutoresetMode.SAME_STEP
except ImportError:  # pragma: no cover
    _SAME_STEP = "SameStep"

from . import _sfsl

#: The paper's 13 candidate rotations in degrees; ``Discrete(13)`` action k is CANDIDATES[k].
CANDIDATES = np.array(_sfsl.candidates(), dtype=np.float64)

_IR_MAX = _sfsl.ir_max()
#: The sensor groups of Eq. 7, in the order of the ``"grouped"`` observation (then theta).
GROUP_NAMES = tuple(_sfsl.group_names())
#: The action space's bound: a continuous action is a rotation within ±MAX_ROTATION_DEG.
MAX_ROTATION_DEG = _sfsl.max_rotation_deg()


def _spaces(observation: str, action: str) -> "tuple[spaces.Box, spaces.Space]":
    if observation == "raw":
        low = np.array([0.0] * 8 + [-180.0])
        high = np.array([_IR_MAX] * 8 + [180.0])
    elif observation == "grouped":
        low = np.array([0.0] * len(GROUP_NAMES) + [-180.0])
        high = np.array([_IR_MAX] * len(GROUP_NAMES) + [180.0])
    else:
        raise ValueError(f"observation must be 'raw' or 'grouped', got {observation!r}")
    obs_space = spaces.Box(low=low, high=high, dtype=np.float64)
    if action == "continuous":
        act_space: spaces.Space = spaces.Box(low=-MAX_ROTATION_DEG, high=MAX_ROTATION_DEG, shape=(1,), dtype=np.float64)
    elif action == "discrete":
        act_space = spaces.Discrete(len(CANDIDATES))
    else:
        raise ValueError(f"action must be 'continuous' or 'discrete', got {action!r}")
    return obs_space, act_space


def _arena_path(arena: "str | os.PathLike[str]") -> str:
    return os.fspath(arena)


class EPuckNavigationEnv(gymnasium.Env):
    """The task of Section 5 for one e-puck: reach a goal in a 120 x 80 cm arena
    without touching anything.

    - observation ``"raw"``: ``Box(9)``, the eight IR readings ps0..ps7 (0..3500) and the
      goal angle theta in degrees (positive to the right); ``"grouped"``: ``Box(4)``,
      the paper's S_left, S_front, S_right (Eq. 7) and theta.
    - action ``"continuous"``: ``Box(-45, 45, (1,))``, the rotation in degrees (positive
      clockwise) before a 1 cm step; ``"discrete"``: ``Discrete(13)``, the paper's
      candidates -45, -30, -20, -15, -10, -5, 0, 5, 10, 15, 20, 30, 45.
    - reward: Eqs. 10-11 (1 at the goal, -1 at a failure, -0.5 near an obstacle, else
      progress toward the goal).
    - ``terminated`` at the goal (closer than 5 cm), ``truncated`` after 300 steps.
    - ``info``: ``failure`` (a contact, or a sensor past the failure threshold),
      ``contact``, ``behaviour`` ("avoid" or "seek", the subsumption's pick),
      ``distance_cm`` (the encoders' distance this episode).
    - After a failure the robot backs up and turns at random (the paper's recovery); the
      observation returned is where the next action is taken.
    - ``reset(seed=s)`` starts episode 1 of run seed s, with the start and goal the batch
      draws for it; ``reset()`` the next episode of the same run.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 30}

    def __init__(
        self,
        arena: "str | os.PathLike[str]" = "arenas/training.toml",
        observation: str = "raw",
        action: str = "continuous",
        render_mode: Optional[str] = None,
        config: "Optional[str | os.PathLike[str]]" = None,
        noise: bool = True,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.observation_space, self.action_space = _spaces(observation, action)
        self._discrete = action == "discrete"
        self._native = _sfsl.NativeEnv(
            _arena_path(arena),
            grouped=observation == "grouped",
            discrete=self._discrete,
            config=os.fspath(config) if config is not None else None,
            noise=noise,
        )
        self.render_mode = render_mode
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            # Unseeded: a run seed from Gymnasium's generator, so it is still reproducible
            # through gymnasium's own seeding.
            seed = int(self.np_random.integers(0, 2**63 - 1))
        if seed is not None:
            self._seeded = True
        obs = self._native.reset(seed)
        return np.asarray(obs, dtype=np.float64), {}

    def step(self, action: Any):
        a = float(action) if self._discrete else float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if self._discrete and not self.action_space.contains(int(a)):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        obs, reward, terminated, truncated, failure, contact, behaviour, distance = self._native.step(a)
        info = {"failure": failure, "contact": contact, "behaviour": behaviour, "distance_cm": distance}
        return np.asarray(obs, dtype=np.float64), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> Optional[str]:
        if self.render_mode == "ansi":
            return self._native.render()
        return None

    def state(self) -> "tuple[tuple[float, float, float], tuple[float, float]]":
        """The robot's pose (x cm, y cm, heading radians) and the goal (x cm, y cm)."""
        pose, goal = self._native.state()
        return tuple(pose), tuple(goal)


class EPuckNavigationVectorEnv(VectorEnv):
    """N e-pucks in one arena, stepped in one call into Rust (no Python loop). Robot i of
    a ``reset(seed=s)`` is run seed s + i. A robot whose episode ends starts its next one
    in the same step (same-step autoreset): ``info["final_obs"]`` holds the observations
    where those episodes ended, ``info["_final_obs"]`` which robots they are."""

    metadata = {"autoreset_mode": _SAME_STEP}

    def __init__(
        self,
        num_envs: int = 64,
        arena: "str | os.PathLike[str]" = "arenas/training.toml",
        observation: str = "raw",
        action: str = "continuous",
        config: "Optional[str | os.PathLike[str]]" = None,
        noise: bool = True,
        **kwargs: Any,
    ) -> None:
        self.num_envs = int(num_envs)
        self.single_observation_space, self.single_action_space = _spaces(observation, action)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._width = self.single_observation_space.shape[0]
        self._discrete = action == "discrete"
        self._native = _sfsl.NativeVecEnv(
            _arena_path(arena),
            self.num_envs,
            grouped=observation == "grouped",
            discrete=self._discrete,
            config=os.fspath(config) if config is not None else None,
            noise=noise,
        )
        self._seeded = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is None and not self._seeded:
            seed = int(np.random.default_rng().integers(0, 2**62))
        if seed is not None:
            self._seeded = True
        obs = np.frombuffer(self._native.reset(seed), dtype="<f8").reshape(self.num_envs, self._width)
        return obs.copy(), {}

    def step(self, actions: Any):
        a = np.ascontiguousarray(np.asarray(actions, dtype="<f8").reshape(self.num_envs))
        obs, rew, term, trunc, fail, finals = self._native.step(a.tobytes())
        obs = np.frombuffer(obs, dtype="<f8").reshape(self.num_envs, self._width).copy()
        terminated = np.frombuffer(term, dtype=np.uint8).astype(bool)
        truncated = np.frombuffer(trunc, dtype=np.uint8).astype(bool)
        info: dict = {"failure": np.frombuffer(fail, dtype=np.uint8).astype(bool)}
        done = terminated | truncated
        if done.any():
            final = np.zeros((self.num_envs, self._width))
            final[done] = np.frombuffer(finals, dtype="<f8").reshape(-1, self._width)
            info["final_obs"] = final
            info["_final_obs"] = done
        return obs, np.frombuffer(rew, dtype="<f8").copy(), terminated, truncated, info
