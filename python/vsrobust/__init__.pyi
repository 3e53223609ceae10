# Type stubs of the vsrobust Python module (docstrings: help(vsrobust.<name>), docs/python.md).
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

from ._errors import ConfigError as ConfigError
from ._errors import FileError as FileError
from ._errors import InputError as InputError
from ._errors import Interrupted as Interrupted
from ._errors import WriteError as WriteError

__version__: str
PRESETS: Tuple[str, ...]
STATUS_NAMES: Tuple[str, ...]
CONTROLLER_NAMES: Tuple[str, ...]
mpi_available: bool

#: An experiment: a dict, a JSON string, a path to a JSON file, or a preset name.
Config = Union[Mapping[str, Any], str, "os.PathLike[str]"]
FloatArray = npt.NDArray[np.float64]

class Result:
    row: Dict[str, Any]
    config: Dict[str, Any]
    trial: int
    p_star: FloatArray  # (N, 2) px
    t: Optional[FloatArray]  # (n,) s
    q: Optional[FloatArray]  # (n, 4)
    qhat: Optional[FloatArray]  # (n, 4)
    e: Optional[FloatArray]  # (n, 3)
    v: Optional[FloatArray]  # (n, 3) m/s
    omega: Optional[FloatArray]  # (n, 3) rad/s
    pixels: Optional[FloatArray]  # (n, N, 2) px, pinhole, no lens or noise
    pixels_measured: Optional[FloatArray]  # (n, N, 2) px, as delivered; NaN: no frame
    V: Optional[FloatArray]  # (n,)

class RunOutcome(TypedDict):
    output: str
    trials: int
    total: int
    interrupted: bool
    stopped_early: bool
    seconds: float

class Column(TypedDict, total=False):
    name: str
    unit: str
    type: str
    description: str
    since: int
    names: List[str]

def validate(config: Config) -> Dict[str, Any]: ...
def simulate(
    config: Config,
    trial: int = 0,
    controller: Optional[str] = None,
    record_every: int = 1,
    *,
    record: bool = True,
) -> Result: ...
def conditions(config: Config, trial: int = 0) -> Dict[str, Any]: ...
def conditions_box(config: Config, budget: int = 4000) -> Dict[str, Any]: ...
def worst(
    config: Config,
    objective: str,
    output: Union[str, "os.PathLike[str]"],
    budget: int = 1000,
    *,
    trials: int = 1000,
    against: Optional[Union[str, "os.PathLike[str]"]] = None,
    stream_trial: Optional[int] = None,
    controller: Optional[str] = None,
    force: bool = False,
) -> Dict[str, Any]: ...
def run(
    config: Optional[Config],
    output: Union[str, "os.PathLike[str]"],
    threads: Optional[int] = None,
    resume: bool = False,
    progress: Union[bool, Callable[[int, int], Any]] = True,
    *,
    force: bool = False,
    trials: Optional[int] = None,
    block: int = 1024,
) -> RunOutcome: ...
def summarize(
    path: Union[str, "os.PathLike[str]"],
    by: Optional[str] = None,
    bins: int = 10,
    equal_width: bool = False,
    expect: Sequence[str] = (),
) -> Dict[str, Any]: ...
def read_trials(path: Union[str, "os.PathLike[str]"], as_frame: bool = False) -> Any: ...
def margins(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]: ...
def results_info(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]: ...
def columns() -> List[Column]: ...
def schema() -> Dict[str, Any]: ...
def preset(name: str) -> Dict[str, Any]: ...
def wilson_interval(successes: int, n: int, z: float = ...) -> Tuple[float, float]: ...
def clopper_pearson_interval(successes: int, n: int, alpha: float = 0.05) -> Tuple[float, float]: ...
def check(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]: ...
def recorded(path: Union[str, "os.PathLike[str]"]) -> List[Tuple[int, str]]: ...
def read_result(
    path: Union[str, "os.PathLike[str]"], trial: int, controller: Optional[str] = None
) -> Result: ...
def sampled_parameters(config: Config) -> List[Dict[str, Any]]: ...
def with_overrides(config: Config, assignments: Sequence[str]) -> Dict[str, Any]: ...
def sensitivity(
    path: Union[str, "os.PathLike[str]"], output: str = "converged", bootstrap: int = 500
) -> Dict[str, Any]: ...
