"""Type stubs of the extension module (re-exported by ``wobble``)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]

__version__: str

class WobbleError(ValueError):
    """An error reported by wobble; the message is the CLI's."""

class Survey:
    """A survey line in memory (immutable, picklable)."""

    def __init__(self, path: _Path, *, head: int = 1, installation: Optional[_Path] = None) -> None: ...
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

def read_survey(path: _Path, *, head: int = 1, installation: Optional[_Path] = None) -> Survey: ...
def read_surveys(
    path: _Path, *, head: Union[int, str] = "all", installation: Optional[_Path] = None
) -> List[Survey]: ...
# Keyword options: those of the application layer shared with the CLI
# (wobble_app::LineOptions, SiteSimulationOptions, CalibrateOptions).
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
    origin: Optional[Tuple[float, float]] = None,
    boresight_roll_deg: float = 0.0,
    boresight_pitch_deg: float = 0.0,
    boresight_heading_deg: float = 0.0,
    sss_error_m_per_s: float = 0.0,
    beams: Optional[int] = None,
    depth_m: Optional[float] = None,
    slope_deg: float = 0.0,
    roughness_m: float = 0.0,
    sand_waves: Optional[Sequence[float]] = None,
    bank: Optional[Sequence[float]] = None,
    seabed_seed: Optional[int] = None,
    line_centre: Optional[Tuple[float, float]] = None,
    sonar: str = "em2040",
    svp: bool = False,
    noise_fraction: float = 0.0003,
    heading_deg: float = 30.0,
    speed_ms: float = 4.0,
    motion_scale: float = 1.0,
    max_steer_deg: float = 90.0,
    installation_from: Optional[_Path] = None,
    head: int = 1,
    installation: Optional[_Path] = None,
) -> str: ...
def simulate_site(
    outdir: _Path,
    *,
    pattern: str = "reciprocal",
    lines: int = 2,
    turn_s: float = 60.0,
    seed: int = 1,
    pings: int = 400,
    latency_ms: float = 10.0,
    roll_scale: float = 1.02,
    yaw_deg: float = 2.0,
    lever_dx: float = 0.5,
    lever_dy: float = 0.5,
    origin: Optional[Tuple[float, float]] = None,
    boresight_roll_deg: float = 0.0,
    boresight_pitch_deg: float = 0.0,
    boresight_heading_deg: float = 0.0,
    sss_error_m_per_s: float = 0.0,
    beams: Optional[int] = None,
    depth_m: Optional[float] = None,
    slope_deg: float = 0.0,
    roughness_m: float = 0.0,
    sand_waves: Optional[Sequence[float]] = None,
    bank: Optional[Sequence[float]] = None,
    seabed_seed: Optional[int] = None,
    line_centre: Optional[Tuple[float, float]] = None,
    sonar: str = "em2040",
    svp: bool = False,
    noise_fraction: float = 0.0003,
    heading_deg: float = 30.0,
    speed_ms: float = 4.0,
    motion_scale: float = 1.0,
    max_steer_deg: float = 90.0,
    installation_from: Optional[_Path] = None,
    head: int = 1,
    installation: Optional[_Path] = None,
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
    max_across_m: Optional[float] = None,
    beam_angles: Optional[Tuple[float, float]] = None,
    split_half: bool = False,
    head: int = 1,
    installation: Optional[_Path] = None,
    out_installation: Optional[_Path] = None,
    selection_report: Optional[_Path] = None,
) -> Dict[str, Any]: ...
def calibrate_site(
    surveys: List[Union[Survey, _Path]],
    *,
    method: str = "de",
    seed: int = 1,
    solve: Optional[str] = None,
    surface: Optional[str] = None,
    pings: Optional[Tuple[int, int]] = None,
    symmetric: bool = False,
    flat_area: bool = False,
    max_across_m: Optional[float] = None,
    beam_angles: Optional[Tuple[float, float]] = None,
    cell_m: Optional[float] = None,
    smoothing_m: Optional[float] = None,
    head: Union[int, str] = 1,
    installation: Optional[_Path] = None,
    out_installation: Optional[_Path] = None,
    selection_report: Optional[_Path] = None,
) -> Dict[str, Any]: ...
def installation_values(
    survey_or_path: Union[Survey, _Path],
    calibration: Union[Dict[str, Any], _Path],
) -> Dict[str, Any]: ...
def apply(
    survey_or_path: Union[Survey, _Path],
    calibration: Union[Dict[str, Any], _Path],
) -> Dict[str, npt.NDArray[Any]]: ...
