"""Stable-Baselines3 on the native vector env, with no adapter of your own::

    import sfsl.sb3
    from stable_baselines3 import PPO
    model = PPO("MlpPolicy", sfsl.sb3.make_vec(64, seed=1)).learn(100_000)

``make_vec`` gives N robots stepped in one call into Rust (in parallel on the machine's
threads) as an SB3 ``VecEnv``, inside SB3's ``VecMonitor`` (episode returns and lengths
for SB3's logger). The observations are normalized (float32) unless ``normalize=False``.
Stable-Baselines3 is an optional dependency (``pip install ./python[sb3]``); this module
alone needs it.

The single env works with SB3 unchanged too: ``make_vec_env("sfsl/EPuckNavigation-v0",
n_envs=2)`` and ``PPO("MlpPolicy", "sfsl/EPuckNavigation-v0")``.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

try:
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor
except ImportError as e:  # pragma: no cover
    raise ImportError(
        "sfsl.sb3 needs Stable-Baselines3: pip install stable-baselines3 (or ./python[sb3])"
    ) from e

from .env import _END_KEYS, _INFO_KEYS, _RESET_KEYS, EPuckNavigationVectorEnv

__all__ = ["SfslVecEnv", "make_vec"]


class SfslVecEnv(VecEnv):
    """The native vector env as an SB3 ``VecEnv``: same-step autoreset, each ended robot's
    ``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` as SB3 reads
    them, and its ``is_success`` (the goal with no failure: ``EvalCallback``'s success
    rate), ``end`` and ``episode_failures``; ``reset_infos`` hold each robot's episode
    start (``seed``, ``episode_number``, ``start``, ``goal``). Robot i of a reset with
    seed s is run seed s + i (SB3's ``seed()`` convention). A keyword
    ``EPuckNavigationVectorEnv`` does not take is TypeError naming it."""

    def __init__(self, num_envs: int = 64, **kwargs: Any) -> None:
        self.venv = EPuckNavigationVectorEnv(num_envs, autoreset_mode="same_step", **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: Optional[np.ndarray] = None

    def reset(self) -> np.ndarray:
        seed = self._seeds[0] if self._seeds and self._seeds[0] is not None else None
        obs, info = self.venv.reset(seed=seed)
        self._reset_seeds()
        self.reset_infos = [{k: info[k][i] for k in _RESET_KEYS} for i in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list = [{} for _ in range(self.num_envs)]
        for k in _INFO_KEYS:
            if k in info:
                for i in np.flatnonzero(info["_" + k]):
                    infos[i][k] = info[k][i]
        if dones.any():
            final = info["final_info"]
            for i in np.flatnonzero(dones):
                for k in _INFO_KEYS + _END_KEYS:
                    infos[i][k] = final[k][i]
                self.reset_infos[i] = {k: info[k][i] for k in _RESET_KEYS}
                infos[i]["terminal_observation"] = info["final_obs"][i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list:
        f = getattr(self.venv, method_name)
        return [f(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        return [None for _ in range(self.num_envs)]


def make_vec(num_envs: int = 64, seed: Optional[int] = None, monitor: bool = True, **kwargs: Any) -> VecEnv:
    """``num_envs`` robots as an SB3 ``VecEnv`` (inside ``VecMonitor`` unless
    ``monitor=False``), seeded with ``seed`` at the first reset if given; ``kwargs`` go to
    ``EPuckNavigationVectorEnv`` (arena, observation, action, normalize, config, noise,
    seek_rule, max_episode_steps), and one it does not take is TypeError naming it."""
    env: VecEnv = SfslVecEnv(num_envs, **kwargs)
    if seed is not None:
        env.seed(seed)
    return VecMonitor(env) if monitor else env
