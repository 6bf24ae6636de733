"""The native half of sfsl (Rust, PyO3). Arrays cross as little-endian bytes."""

from typing import List, Optional, Tuple

build: dict

def candidates() -> List[float]: ...
def run_batch_json(
    runs: int = 30,
    seed: int = 1,
    methods: Optional[List[str]] = None,
    arena: Optional[str] = None,
    test_arenas: Optional[List[str]] = None,
    demos: Optional[str] = None,
    config: Optional[str] = None,
    noise: bool = True,
) -> str: ...

class NativeEnv:
    def __init__(
        self, arena: str, grouped: bool = False, discrete: bool = False, config: Optional[str] = None, noise: bool = True
    ) -> None: ...
    def reset(self, seed: Optional[int] = None) -> List[float]: ...
    def step(self, action: float) -> Tuple[List[float], float, bool, bool, bool, bool, str, float]: ...
    def state(self) -> Tuple[Tuple[float, float, float], Tuple[float, float]]: ...
    @property
    def max_steps(self) -> int: ...
    def render(self, cols: int = 122, rows: int = 42) -> str: ...

class NativeVecEnv:
    def __init__(
        self,
        arena: str,
        num_envs: int,
        grouped: bool = False,
        discrete: bool = False,
        config: Optional[str] = None,
        noise: bool = True,
    ) -> None: ...
    def reset(self, seed: Optional[int] = None) -> bytes: ...
    def step(self, actions: bytes) -> Tuple[bytes, bytes, bytes, bytes, bytes, bytes]: ...
    @property
    def num_envs(self) -> int: ...

class NativeController:
    @staticmethod
    def load(path: str) -> "NativeController": ...
    def act(self, obs: List[float]) -> float: ...
    @property
    def method(self) -> str: ...
