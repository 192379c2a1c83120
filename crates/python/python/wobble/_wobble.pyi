"""Type stubs of the extension module (re-exported by ``wobble``)."""

import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]

__version__: str

class WobbleError(ValueError):
    """An error reported by wobble; the message is the CLI's."""

class Survey:
    """A survey line in memory (immutable, picklable)."""

    def __init__(self, path: _Path, *, head: int = 1) -> None: ...
    @property
    def pings(self) -> int: ...
    @property
    def soundings(self) -> int: ...
    @property
    def time_span(self) -> Optional[Tuple[float, float]]: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def ping_numbers(self) -> Optional[Tuple[int, int]]: ...
    @property
    def has_svp(self) -> bool: ...
    @property
    def source(self) -> Optional[str]: ...
    @property
    def warnings(self) -> List[str]: ...

def read_survey(path: _Path, *, head: int = 1) -> Survey: ...
def simulate(
    outdir: _Path,
    *,
    seed: int = 1,
    pings: int = 400,
    latency_ms: float = 10.0,
    roll_scale: float = 1.02,
    yaw_deg: float = 2.0,
    lever_dx: float = 0.5,
    lever_dy: float = 0.5,
    beams: Optional[int] = None,
    depth_m: Optional[float] = None,
    slope_deg: float = 0.0,
    roughness_m: float = 0.0,
    sonar: str = "em2040",
    svp: bool = False,
    noise_fraction: float = 0.0003,
) -> str: ...
def simulate_site(
    outdir: _Path,
    *,
    pattern: str = "reciprocal",
    lines: int = 2,
    seed: int = 1,
    pings: int = 400,
    latency_ms: float = 10.0,
    roll_scale: float = 1.02,
    yaw_deg: float = 2.0,
    lever_dx: float = 0.5,
    lever_dy: float = 0.5,
    roughness_m: float = 0.0,
    sand_waves: Optional[Tuple[float, float, float]] = None,
) -> List[str]: ...
def calibrate(
    survey_or_path: Union[Survey, _Path],
    *,
    method: str = "de",
    seed: int = 1,
    solve: str = "latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y",
    surface: str = "plane",
    pings: Optional[Tuple[int, int]] = None,
    symmetric: bool = False,
    flat_area: bool = False,
) -> Dict[str, Any]: ...
def calibrate_site(
    surveys: List[Union[Survey, _Path]],
    *,
    method: str = "de",
    seed: int = 1,
    solve: str = "latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y",
    cell_m: Optional[float] = None,
    smoothing_m: Optional[float] = None,
) -> Dict[str, Any]: ...
def apply(
    survey_or_path: Union[Survey, _Path],
    calibration: Union[Dict[str, Any], _Path],
) -> Dict[str, npt.NDArray[Any]]: ...
