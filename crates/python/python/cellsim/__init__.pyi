"""Type stubs of the cellsim module."""

import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class Error(ValueError):
    """Invalid input; the message names what is wrong and what would be valid."""

Window = Tuple[float, float]
PathLike = Union[str, "os.PathLike[str]"]

class Analysis:
    report: Dict[str, Any]
    curves: Dict[str, Dict[str, npt.NDArray[np.float64]]]
    summary: str
    @property
    def exponents(self) -> Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Any: ...

def analyze(
    data: Union[npt.NDArray[np.float64], Mapping[str, Any], Any],
    times: Optional[npt.ArrayLike] = None,
    *,
    x: Optional[npt.NDArray[np.float64]] = None,
    x0: float = 0.0,
    name: Optional[str] = None,
    geometry: Optional[str] = None,
    layout: Optional[str] = None,
    dx: Optional[float] = None,
    x_range: Optional[Window] = None,
    bins: Optional[int] = None,
    arc_length: Optional[float] = None,
    max_empty: float = 0.1,
    open: bool = False,
    velocity_window: Optional[Window] = None,
    beta_window: Optional[Window] = None,
    alpha_loc_window: Optional[Window] = None,
    zeta_window: Optional[Window] = None,
    crossover_window: Optional[Window] = None,
    lambda_window: Optional[Window] = None,
    k_window: Optional[Window] = None,
    df_window: Optional[Window] = None,
    df_colony_window: Optional[Window] = None,
    detrend: str = "mean",
    time: Optional[float] = None,
    all_times: bool = False,
    class_sigma: float = 2.0,
    class_tolerance: float = 0.0,
    per_decade: int = 10,
) -> Analysis: ...

class Simulation:
    """A colony simulation, bit for bit as `cellsim run` for the same configuration and seed."""

    def __init__(
        self,
        config: Union[None, str, "os.PathLike[str]", Mapping[str, Any]] = None,
        *,
        seed: Optional[int] = None,
        steps: Optional[int] = None,
    ) -> None: ...
    @staticmethod
    def resume(path: PathLike) -> "Simulation": ...
    def step(self, n: int = 1) -> None: ...
    def run(self, until: Optional[float] = None) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def step_count(self) -> int: ...
    @property
    def cell_count(self) -> int: ...
    @property
    def config(self) -> str: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def velocities(self) -> npt.NDArray[np.float64]: ...
    def cells(self, pins: bool = False) -> Dict[str, npt.NDArray[Any]]: ...
    def checkpoint(self, path: PathLike) -> None: ...
    def write_snapshot(self, path: PathLike) -> None: ...

def presets() -> List[str]: ...
def run(
    config: Any = None,
    out: PathLike = "cellsim-out",
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    checkpoint_every: int = 0,
    vtp_every: int = 0,
    xyz_every: int = 0,
    xyz_nodes: bool = False,
    traj_every: int = 0,
    max_speed: Optional[float] = None,
    run_id: int = 0,
    overwrite: bool = False,
) -> Dict[str, Any]: ...
def resume(out: PathLike) -> Dict[str, Any]: ...
def ensemble(
    config: Any = None,
    out: PathLike = "cellsim-ensemble",
    runs: int = 10,
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    output_every: Optional[int] = None,
    threads: Optional[int] = None,
) -> str: ...
def study(
    config: Any = None,
    out: PathLike = "cellsim-study",
    runs: int = 10,
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    output_every: Optional[int] = None,
    threads: Optional[int] = None,
    dx: Optional[float] = None,
    max_empty: float = 0.25,
) -> Dict[str, Any]: ...
def read_trajectory(path: PathLike) -> Dict[str, Any]: ...
def read_checkpoint(path: PathLike) -> Dict[str, Any]: ...
