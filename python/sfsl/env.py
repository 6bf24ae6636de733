"""The Gymnasium classes around the native environment (``sfsl._sfsl``).

Spaces. ``normalize=True`` (the default) gives float32 observations scaled to [0, 1] (the
IR values over their maximum, 3500) and [-1, 1] (theta over 180°), and a continuous
action in [-1, 1] (times 45° is the rotation): what neural-network learners such as
Stable-Baselines3's DQN and PPO need (on the raw form DQN reached no goal in 200k steps).
``normalize=False`` gives the paper's units in float64: IR 0..3500, theta and the rotation
in degrees.

Actions. A continuous action is a number or an array of shape (1,); NaN, ±inf, None and
any other shape raise ValueError; a value out of range is clipped to the Box (its
convention). A discrete action is an integer 0..12 (a Python or numpy integer, or an
integer array of one element); anything else raises ValueError.

Episodes. ``step`` before ``reset``, or after an episode ended (terminated or truncated),
raises ``gymnasium.error.ResetNeeded``; ``step`` after ``close`` raises
``gymnasium.error.ClosedEnvironmentError``. A seed is an integer 0 .. 2**64 - 1; any other
raises ValueError with the same message on the single and the vector env.

Pickling (``pickle``, ``copy.deepcopy``, ``cloudpickle``) keeps the exact state: the
environment is rebuilt from its arguments and replays the actions since its last seeded
reset (the simulation is deterministic), so the copy's next step is the original's. The
replay log costs 8 bytes a step (a robot-step for the vector env) since that reset.
"""

from __future__ import annotations

import operator
import os
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.error import ClosedEnvironmentError, ResetNeeded
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

try:  # gymnasium >= 1.1 names the autoreset modes
    from gymnasium.vector import AutoresetMode

    _SAME_STEP: Any = AutoresetMode.SAME_STEP
    _NEXT_STEP: Any = AutoresetMode.NEXT_STEP
except ImportError:  # pragma: no cover
    _SAME_STEP, _NEXT_STEP = "SameStep", "NextStep"

from . import _sfsl
from . import arenas as _arenas

#: The paper's 13 candidate rotations in degrees; ``Discrete(13)`` action k is CANDIDATES[k].
CANDIDATES = np.array(_sfsl.candidates(), dtype=np.float64)

_IR_MAX = _sfsl.ir_max()
#: The sensor groups of Eq. 7, in the order of the ``"grouped"`` observation (then theta).
GROUP_NAMES = tuple(_sfsl.group_names())
#: The action space's bound: a continuous action is a rotation within ±MAX_ROTATION_DEG.
MAX_ROTATION_DEG = _sfsl.max_rotation_deg()
#: The most steps of an episode at the defaults (the engine's ``protocol.max_steps``, the
#: paper's): ``spec.max_episode_steps``.
MAX_EPISODE_STEPS = _sfsl.protocol_settings()["max_steps"]

#: The render modes of both envs.
_RENDER_MODES = ("ansi", "rgb_array")

_SEED_MESSAGE = "a seed is an integer 0 .. 2**64 - 1 (or None), got {!r}"


def _integer(value: Any, message: str) -> int:
    """`value` as an int (a Python or numpy integer, not a bool), or ValueError with
    `message` formatted with it."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(message.format(value))
    try:
        return operator.index(value)
    except TypeError:
        raise ValueError(message.format(value)) from None


def check_seed(seed: Any) -> Optional[int]:
    """The seed as an int, or ValueError (one message for the single and vector envs)."""
    if seed is None:
        return None
    s = _integer(seed, _SEED_MESSAGE)
    if not 0 <= s < 2**64:
        raise ValueError(_SEED_MESSAGE.format(seed))
    return s


def _spaces(observation: str, action: str, normalize: bool) -> "tuple[spaces.Box, spaces.Space]":
    if observation == "raw":
        n = 8
    elif observation == "grouped":
        n = len(GROUP_NAMES)
    else:
        raise ValueError(f"observation must be 'raw' or 'grouped', got {observation!r}")
    if normalize:
        low = np.array([0.0] * n + [-1.0], dtype=np.float32)
        high = np.ones(n + 1, dtype=np.float32)
        obs_space = spaces.Box(low=low, high=high, dtype=np.float32)
    else:
        low = np.array([0.0] * n + [-180.0])
        high = np.array([_IR_MAX] * n + [180.0])
        obs_space = spaces.Box(low=low, high=high, dtype=np.float64)
    if action == "continuous":
        bound = 1.0 if normalize else MAX_ROTATION_DEG
        dtype = np.float32 if normalize else np.float64
        act_space: spaces.Space = spaces.Box(low=-bound, high=bound, shape=(1,), dtype=dtype)
    elif action == "discrete":
        act_space = spaces.Discrete(len(CANDIDATES))
    else:
        raise ValueError(f"action must be 'continuous' or 'discrete', got {action!r}")
    return obs_space, act_space


def _arena_path(arena: "str | os.PathLike[str] | None") -> str:
    """A shipped arena's name ("training", "paper-length/test-1") or a file path; neither
    is ValueError listing the shipped names."""
    if arena is None:
        return str(_arenas.path("training"))
    text = os.fspath(arena)
    if text in _arenas.NAMES:
        return str(_arenas.path(text))
    if not os.path.exists(text):
        raise ValueError(
            f"arena {text!r}: no such file, and not a shipped arena; the shipped arenas "
            f"(sfsl.arenas.NAMES) are {', '.join(_arenas.NAMES)}"
        )
    return text


def check_max_episode_steps(n: Any) -> Optional[int]:
    """``max_episode_steps`` as an int, or None for the configuration's (the protocol's
    300); its range is the configuration's ``protocol.max_steps``, checked in Rust."""
    return None if n is None else _integer(n, "max_episode_steps is an integer (or None), got {!r}")


def check_options(options: Optional[dict]) -> None:
    """``reset``'s options: this env takes none, so any key is ValueError naming it."""
    if options:
        keys = ", ".join(repr(k) for k in options)
        raise ValueError(f"reset(options=...): this env takes no options, got {keys}")


def check_num_envs(num_envs: Any) -> int:
    """``num_envs`` as an int (its range, 1 .. 1,000,000, is checked in Rust)."""
    return _integer(num_envs, "num_envs is an integer, got {!r}")


def _registered(**kwargs: Any) -> "EPuckNavigationEnv":
    """The registered id's entry point: the env with its own step limit set to the one
    ``gymnasium.make`` was given (``max_episode_steps=N``), so that a limit above the
    protocol's 300 is honoured and each ending carries its info. Gymnasium keeps that
    argument for its ``TimeLimit`` wrapper and never passes it on, so it is read from
    ``make``'s own frame (found by its code object, not its name); -1 (no TimeLimit)
    keeps the protocol's limit. Called any other way, the env has the protocol's limit."""
    import sys

    from gymnasium.envs import registration

    if "max_episode_steps" not in kwargs:
        frame = sys._getframe(1)
        for _ in range(4):
            if frame is None:
                break
            if frame.f_code is registration.make.__code__:
                n = frame.f_locals.get("max_episode_steps")
                if isinstance(n, int) and not isinstance(n, bool) and n > 0:
                    kwargs["max_episode_steps"] = n
                break
            frame = frame.f_back
    return EPuckNavigationEnv(**kwargs)


class EPuckNavigationEnv(gymnasium.Env):
    """The task of Section 5 for one e-puck: reach a goal in a 120 x 80 cm arena
    without touching anything.

    - observation ``"raw"``: ``Box(9)``, the eight IR readings ps0..ps7 and the goal angle
      theta (positive to the right); ``"grouped"``: ``Box(4)``, the paper's S_left,
      S_front, S_right (Eq. 7) and theta. Scaled to [0, 1] and [-1, 1] in float32 with
      ``normalize=True`` (the default), in the paper's units (0..3500, degrees) in
      float64 with ``normalize=False``.
    - action ``"continuous"``: ``Box(1)``, the rotation (positive clockwise) before a 1 cm
      step, in [-1, 1] (x 45°) normalized, in degrees (±45) raw; ``"discrete"``:
      ``Discrete(13)``, the paper's candidates -45, -30, -20, -15, -10, -5, 0, 5, 10, 15,
      20, 30, 45.
    - reward: Eqs. 10-11: 1 at the goal, -1 at a failure, -0.5 near an obstacle, else the
      change of the heading error d = |theta before| - |theta after| (radians at the
      defaults) over 100, with -0.05 more when d <= 0: turning toward the goal earns a
      little, turning away or driving straight on costs. It is not progress toward the
      goal: a successful episode can have a negative return.
    - ``terminated`` at the goal (closer than 5 cm): terminated means the goal was
      reached. ``truncated`` at the step limit: ``max_episode_steps`` (the constructor's,
      or ``gymnasium.make(..., max_episode_steps=N)``'s), by default the configuration's
      ``protocol.max_steps`` (``MAX_EPISODE_STEPS``, the paper's 300). A failure never
      ends an episode.
    - ``info`` at every step: ``failure`` (a contact, or a sensor past the failure
      threshold), ``contact``, ``behaviour`` ("avoid" or "seek", the subsumption's pick),
      ``distance_cm`` (the encoders' distance this episode). At the step that ends an
      episode also ``is_success`` (the goal reached with no failure on the way: what SB3's
      ``Monitor`` and ``EvalCallback`` read), ``end`` ("goal" or "time limit") and
      ``episode_failures``.
    - ``reset`` info: ``seed`` (the run seed), ``episode_number`` (from 1; ``episode``
      is the key of Gymnasium's and SB3's episode statistics), ``start`` (x cm, y cm,
      heading radians) and ``goal`` (x cm, y cm), as numpy arrays. ``options`` are
      refused (the env takes none).
    - After a failure the robot backs up and turns at random (the paper's recovery); the
      observation returned is where the next action is taken.
    - ``reset(seed=s)`` starts episode 1 of run seed s, with the start and goal the batch
      draws for it; ``reset()`` the next episode of the same run.
    - ``render_mode="rgb_array"``: the arena as an image (2 pixels a cm, 240 x 160, drawn in
      Rust); ``"ansi"``: as text.
    - ``state()``: the robot's pose (x cm, y cm, heading radians) and the goal (x cm, y cm).
    - ``arena``: a shipped arena's name (``sfsl.arenas.NAMES``; "training" by default) or
      a file.
    - ``seek_rule=True``: in the seek behaviour (no obstacle detected) the paper's fixed
      goal-seeking rule steers and the action is ignored, so a learner acts only where
      the paper's does (the avoidance behaviour).
    """

    metadata = {"render_modes": list(_RENDER_MODES), "render_fps": 30}

    def __init__(
        self,
        arena: "str | os.PathLike[str] | None" = None,
        observation: str = "raw",
        action: str = "continuous",
        render_mode: Optional[str] = None,
        config: "Optional[str | os.PathLike[str]]" = None,
        noise: bool = True,
        normalize: bool = True,
        seek_rule: bool = False,
        max_episode_steps: Optional[int] = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None, 'ansi' or 'rgb_array', got {render_mode!r}")
        max_episode_steps = check_max_episode_steps(max_episode_steps)
        self._args = dict(
            arena=arena, observation=observation, action=action, render_mode=render_mode,
            config=config, noise=noise, normalize=normalize, seek_rule=seek_rule,
            max_episode_steps=max_episode_steps,
        )
        self.observation_space, self.action_space = _spaces(observation, action, normalize)
        self._native = _sfsl.NativeEnv(
            _arena_path(arena),
            grouped=observation == "grouped",
            discrete=action == "discrete",
            config=os.fspath(config) if config is not None else None,
            noise=noise,
            normalize=normalize,
            seek_rule=bool(seek_rule),
            max_steps=max_episode_steps,
        )
        #: The episode's step limit.
        self.max_episode_steps = self._native.max_steps
        self.render_mode = render_mode
        self._seeded = False
        self._closed = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = check_seed(seed)
        check_options(options)
        if self._closed:
            raise ClosedEnvironmentError("reset() on a closed environment")
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            # Unseeded: a run seed from Gymnasium's generator, so it is still reproducible
            # through gymnasium's own seeding.
            seed = int(self.np_random.integers(0, 2**63 - 1))
        if seed is not None:
            self._seeded = True
        return self._native.reset(seed)

    def step(self, action: Any):
        # The action's check, the step, the observation's scaling and the info are one
        # call into Rust (ValueError for a bad action, ResetNeeded without an episode).
        if self._closed:
            raise ClosedEnvironmentError("step() on a closed environment")
        return self._native.step(action)

    def render(self) -> "Optional[str | np.ndarray]":
        if self.render_mode == "ansi":
            return self._native.render()
        if self.render_mode == "rgb_array":
            h, w, data = self._native.render_rgb(2)
            return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3).copy()
        return None

    def close(self) -> None:
        self._closed = True
        super().close()

    def state(self) -> "tuple[tuple[float, float, float], tuple[float, float]]":
        """The robot's pose (x cm, y cm, heading radians) and the goal (x cm, y cm)."""
        pose, goal = self._native.state()
        return tuple(pose), tuple(goal)

    # ----- pickling: rebuilt from the arguments, the steps replayed -----

    def __getstate__(self) -> dict:
        seed, log, needs_reset = self._native.log_state()
        rng = self._np_random.bit_generator.state if self._np_random is not None else None
        return {"args": self._args, "seed": seed, "log": log, "needs_reset": needs_reset,
                "seeded": self._seeded, "closed": self._closed, "np_random": rng}

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state["args"])
        self._native.restore(state["seed"], state["log"], state["needs_reset"])
        self._seeded, self._closed = state["seeded"], state["closed"]
        if state["np_random"] is not None:
            self._np_random = np.random.Generator(np.random.PCG64())
            self._np_random.bit_generator.state = state["np_random"]


_registered.metadata = EPuckNavigationEnv.metadata  # type: ignore[attr-defined]

#: The info keys of every step.
_INFO_KEYS = ("failure", "contact", "behaviour", "distance_cm")
#: The info keys of an episode's last step.
_END_KEYS = ("is_success", "end", "episode_failures")
#: The info keys of a reset.
_RESET_KEYS = ("seed", "episode_number", "start", "goal")


class EPuckNavigationVectorEnv(VectorEnv):
    """N e-pucks in one arena, stepped in one call into Rust (no Python loop), in
    parallel on the machine's threads (the results do not depend on how many). Robot i of
    a ``reset(seed=s)`` is run seed s + i, as in Gymnasium's ``SyncVectorEnv``.

    Autoreset: ``autoreset_mode="next_step"`` (the default, Gymnasium's, so
    ``gymnasium.make_vec(..., vectorization_mode="sync")`` behaves the same): the step
    after a robot's episode ended resets it (its action is ignored, reward 0).
    ``"same_step"``: the ended robot starts its next episode in the same step;
    ``info["final_obs"]`` and ``info["final_info"]`` hold where and how it ended
    (``info["_final_obs"]`` which robots). The per-step ``info`` keys (``failure``,
    ``contact``, ``behaviour``, ``distance_cm``) come with their ``_key`` masks, as
    ``SyncVectorEnv`` gives them; an ended episode's ``is_success``, ``end`` and
    ``episode_failures`` and a started one's ``seed``, ``episode``, ``start`` and ``goal``
    come where ``SyncVectorEnv`` puts them (``start`` and ``goal`` as (n, 3) and (n, 2)
    arrays). Every action is checked before any robot moves.

    Every option of the single env is an option here (``seek_rule``,
    ``max_episode_steps``, ...), and a keyword the class does not take is TypeError naming
    it. ``render_mode="rgb_array"``: ``render()`` draws the first 16 robots (each in its
    own copy of the arena) as a grid of 4 columns; ``"ansi"``: the first robot's arena
    in text."""

    #: The most robots ``render`` draws.
    RENDER_ROBOTS = 16

    def __init__(
        self,
        num_envs: int = 64,
        arena: "str | os.PathLike[str] | None" = None,
        observation: str = "raw",
        action: str = "continuous",
        config: "Optional[str | os.PathLike[str]]" = None,
        noise: bool = True,
        normalize: bool = True,
        autoreset_mode: Any = "next_step",
        render_mode: Optional[str] = None,
        seek_rule: bool = False,
        max_episode_steps: Optional[int] = None,
    ) -> None:
        num_envs = check_num_envs(num_envs)
        max_episode_steps = check_max_episode_steps(max_episode_steps)
        if render_mode is not None and render_mode not in _RENDER_MODES:
            raise ValueError(f"render_mode must be None, 'ansi' or 'rgb_array', got {render_mode!r}")
        mode = str(getattr(autoreset_mode, "value", autoreset_mode)).lower().replace("_", "").replace("-", "")
        if mode not in ("nextstep", "samestep"):
            raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step', got {autoreset_mode!r}")
        self._same_step = mode == "samestep"
        self.metadata = {
            "autoreset_mode": _SAME_STEP if self._same_step else _NEXT_STEP,
            "render_modes": list(_RENDER_MODES),
        }
        self._args = dict(
            num_envs=num_envs, arena=arena, observation=observation, action=action, config=config,
            noise=noise, normalize=normalize, autoreset_mode="same_step" if self._same_step else "next_step",
            render_mode=render_mode, seek_rule=seek_rule, max_episode_steps=max_episode_steps,
        )
        self.single_observation_space, self.single_action_space = _spaces(observation, action, normalize)
        self._discrete = action == "discrete"
        # The native env first: it checks num_envs's range before numpy sees it.
        self._native = _sfsl.NativeVecEnv(
            _arena_path(arena),
            num_envs,
            grouped=observation == "grouped",
            discrete=self._discrete,
            config=os.fspath(config) if config is not None else None,
            noise=noise,
            same_step=self._same_step,
            normalize=normalize,
            seek_rule=bool(seek_rule),
            max_steps=max_episode_steps,
        )
        self.num_envs = num_envs
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._width = self.single_observation_space.shape[0]
        #: The episode's step limit.
        self.max_episode_steps = self._native.max_steps
        self._seeded = False
        self._started = False
        self._closed = False
        self._log_seed: Optional[int] = None
        self._log: list = []

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = check_seed(seed)
        check_options(options)
        if self._closed:
            raise ClosedEnvironmentError("reset() on a closed environment")
        if seed is None and not self._seeded:
            seed = int(np.random.default_rng().integers(0, 2**62))
        if seed is not None:
            if seed + self.num_envs - 1 >= 2**64:
                raise ValueError(_SEED_MESSAGE.format(seed) + f" (robot i is run seed seed + i, for {self.num_envs})")
            self._seeded = True
            self._log_seed, self._log = seed, []
        else:
            self._log.append(None)
        obs, info = self._native.reset(seed)
        self._started = True
        return obs, info

    def render(self) -> "Optional[str | np.ndarray]":
        """``"rgb_array"``: the first ``RENDER_ROBOTS`` robots as a grid of images (4
        columns, 240 x 160 each, a 4-pixel gap); ``"ansi"``: the first robot in text."""
        if self.render_mode == "ansi":
            return self._native.render(0)
        if self.render_mode != "rgb_array":
            return None
        shown = min(self.num_envs, self.RENDER_ROBOTS)
        tiles = []
        for i in range(shown):
            h, w, data = self._native.render_rgb(i, 2)
            tiles.append(np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3))
        cols = min(shown, 4)
        rows = -(-shown // cols)
        gap = 4
        grid = np.full((rows * (h + gap) - gap, cols * (w + gap) - gap, 3), 255, dtype=np.uint8)
        for i, t in enumerate(tiles):
            r, c = divmod(i, cols)
            grid[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = t
        return grid

    def _rotations(self, actions: Any) -> np.ndarray:
        """The whole batch's actions in native form, checked before any robot moves."""
        if actions is None:
            raise ValueError(f"actions must be an array of {self.num_envs}, got None")
        try:
            a = np.asarray(actions)
        except (TypeError, ValueError):
            raise ValueError(f"actions must be an array of {self.num_envs}") from None
        n = self.num_envs
        if not self._discrete and a.dtype in (np.float32, np.float64) and a.shape in ((n,), (n, 1)):
            # The common case: Rust checks each value (finite), clips and scales it.
            return a.astype(np.float64).reshape(n)
        if self._discrete:
            if a.shape not in ((n,), (n, 1)) or not np.issubdtype(a.dtype, np.integer):
                raise ValueError(f"discrete actions are {n} integers 0..12, got dtype {a.dtype} shape {a.shape}")
            # Rust checks the range, robot by robot, before any moves.
            return a.astype(np.float64).reshape(n)
        if a.shape not in ((n,), (n, 1)) or a.dtype == object:
            raise ValueError(f"continuous actions have shape ({n}, 1) or ({n},), got shape {a.shape}")
        try:
            v = a.astype(np.float64).reshape(n)
        except (TypeError, ValueError):
            raise ValueError(f"continuous actions must be numbers, got dtype {a.dtype}") from None
        return v

    def step(self, actions: Any):
        if self._closed:
            raise ClosedEnvironmentError("step() on a closed environment")
        if not self._started:
            raise ResetNeeded("call reset() before step()")
        rot = self._rotations(actions)
        r = self._native.step(rot)
        self._log.append(rot)
        # The info (with its masks, final_obs and final_info) is built in Rust, as
        # SyncVectorEnv builds it.
        return r["obs"], r["rewards"], r["terminated"], r["truncated"], r["info"]

    def close_extras(self, **kwargs: Any) -> None:
        self._closed = True

    def __getstate__(self) -> dict:
        return {"args": self._args, "seed": self._log_seed, "log": list(self._log),
                "started": self._started, "closed": self._closed}

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state["args"])
        if state["seed"] is not None:
            self._native.reset(state["seed"])
            for entry in state["log"]:
                if entry is None:
                    self._native.reset(None)
                else:
                    self._native.step(entry)
            self._seeded = True
        self._log_seed, self._log = state["seed"], list(state["log"])
        self._started, self._closed = state["started"], state["closed"]
