# Type stubs of the stickslip package (python/stickslip/__init__.py). The
# keyword functions take the scenario keywords listed here and any other
# top-level key of their job through **keys. Each function lists the
# scenario keywords itself (rather than **keys: Unpack[...], which Python
# 3.11's typing lacks) so that editors complete and check them;
# tests/python/test_api.py checks that these signatures are the runtime ones.
import os
from typing import Any, Callable, Iterator, Mapping, Sequence, Union

import numpy as np

__version__: str

TraceLike = Union[str, os.PathLike[str], "Table", Mapping[str, Any], Any]

class InputError(ValueError):
    location: str
    message: str
    def __init__(self, line: str, location: str = ..., message: str = ...) -> None: ...

class RunError(RuntimeError): ...
class StickslipWarning(UserWarning): ...

class Table(dict[str, np.ndarray]):
    name: str
    def __init__(self, columns: Mapping[str, Any] = ..., name: str = ...) -> None: ...
    def __getattr__(self, name: str) -> np.ndarray: ...
    @property
    def columns(self) -> list[str]: ...
    @property
    def rows(self) -> int: ...
    def to_dict(self) -> dict[str, np.ndarray]: ...
    def to_pandas(self) -> Any: ...

class Result:
    def __init__(self, data: dict) -> None: ...
    @property
    def ok(self) -> bool: ...
    @property
    def message(self) -> str: ...
    @property
    def wall_seconds(self) -> float: ...
    @property
    def scenario(self) -> dict: ...
    @property
    def summary(self) -> str | None: ...
    @property
    def directory(self) -> str | None: ...
    @property
    def tables(self) -> dict[str, Table]: ...
    def __getitem__(self, key: str) -> Any: ...
    def __contains__(self, key: str) -> bool: ...
    def keys(self) -> Any: ...
    def to_dict(self) -> dict: ...

class SimulationResult(Result):
    @property
    def stick_time(self) -> float: ...
    @property
    def reversals(self) -> int: ...
    @property
    def reversal_times(self) -> np.ndarray: ...
    @property
    def energy(self) -> dict[str, float] | None: ...
    @property
    def num_events(self) -> int: ...
    @property
    def stats(self) -> dict[str, int]: ...
    @property
    def t_end(self) -> float: ...
    @property
    def final_state(self) -> dict: ...
    @property
    def sensitivity(self) -> dict | None: ...
    @property
    def warnings(self) -> list[str] | None: ...
    @property
    def trajectory(self) -> Table: ...
    @property
    def events(self) -> Table: ...
    @property
    def episodes(self) -> Table: ...
    @property
    def stick_episodes(self) -> Table: ...
    def plot(self, window: tuple[float, float] | None = ...) -> Any: ...

class SweepResult(Result):
    @property
    def parameters(self) -> list[str]: ...
    @property
    def shape(self) -> list[int]: ...
    @property
    def points_total(self) -> int: ...
    @property
    def points_resumed(self) -> int: ...
    @property
    def failed_points(self) -> int: ...
    @property
    def convergence_checked(self) -> bool: ...
    @property
    def unconverged_points(self) -> int: ...
    @property
    def points(self) -> Table: ...
    @property
    def poincare(self) -> Table | None: ...
    @property
    def values(self) -> dict[str, np.ndarray]: ...
    @property
    def stick_time(self) -> np.ndarray: ...
    def grid(self, column: str = ...) -> np.ndarray: ...
    def plot(self) -> Any: ...

class EnsembleResult(Result):
    @property
    def samples(self) -> int: ...
    @property
    def samples_resumed(self) -> int: ...
    @property
    def failed_samples(self) -> int: ...
    @property
    def failures(self) -> list[dict] | None: ...
    @property
    def method(self) -> str: ...
    @property
    def replicates(self) -> int | None: ...
    @property
    def parameters(self) -> list[str]: ...
    @property
    def statistics(self) -> dict: ...
    @property
    def files(self) -> list[str]: ...
    @property
    def sample_table(self) -> Table: ...
    @property
    def episode_table(self) -> Table | None: ...
    @property
    def convergence(self) -> Table: ...
    @property
    def stick_time(self) -> dict: ...
    def plot(self) -> Any: ...

class SynthesisResult(Result):
    @property
    def samples(self) -> int: ...
    @property
    def stick_time(self) -> float: ...
    @property
    def stick_episodes(self) -> int: ...
    @property
    def trace(self) -> Table: ...
    @property
    def recipe(self) -> dict: ...
    def plot(self) -> Any: ...

class FitResult(Result):
    @property
    def adequate(self) -> bool: ...
    @property
    def parameters(self) -> dict[str, dict]: ...
    @property
    def identifiable(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def notes(self) -> list[str]: ...
    @property
    def channels(self) -> list[dict]: ...
    @property
    def rmse(self) -> Any: ...
    @property
    def cost(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def simulations(self) -> int: ...
    @property
    def method(self) -> str: ...
    @property
    def comparison(self) -> dict | None: ...
    @property
    def profiles(self) -> dict | None: ...
    @property
    def estimates(self) -> dict[str, float]: ...
    @property
    def std_errors(self) -> dict[str, float | None]: ...
    @property
    def correlation(self) -> np.ndarray: ...
    @property
    def correlation_names(self) -> list[str]: ...
    @property
    def fits(self) -> list[Table]: ...
    @property
    def fit(self) -> Table | None: ...
    def plot(self, experiment: int = ...) -> Any: ...

class DesignResult(Result):
    @property
    def profile(self) -> dict: ...
    @property
    def best_parameters(self) -> dict: ...
    @property
    def objective(self) -> dict: ...
    @property
    def best(self) -> dict: ...
    @property
    def baseline(self) -> dict: ...
    @property
    def constraints(self) -> dict: ...
    @property
    def robustness(self) -> dict: ...
    @property
    def history(self) -> Table: ...
    @property
    def best_trajectory(self) -> Table: ...
    def plot(self) -> Any: ...

class Parameter(tuple):
    @property
    def name(self) -> str: ...
    @property
    def unit(self) -> str: ...
    @property
    def default(self) -> float | str: ...
    @property
    def bounds(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def lower(self) -> float | None: ...
    @property
    def strictly_positive(self) -> bool: ...

def run(
    job: dict | str | os.PathLike[str],
    *,
    out: str | os.PathLike[str] | None = None,
    threads: int | None = None,
    progress: bool | Callable[[int, int], object] = True,
    base_dir: str | os.PathLike[str] | None = None,
) -> dict: ...

def validate(job: dict | str | os.PathLike[str], *, base_dir: str | os.PathLike[str] | None = None) -> str: ...

def params() -> list[Parameter]: ...

def read_trace(path: str | os.PathLike[str], *, as_frame: bool = False) -> Any: ...

def simulate(
    *,
    sample_interval: float = 0.005,
    every_step: bool = False,
    sensitivity: bool | dict = False,
    limits: dict | None = None,
    energy: bool = True,
    trajectory: bool = True,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    t_a: float = 30,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> SimulationResult: ...

def sweep(
    parameter: str | None = None,
    start: float | None = None,
    stop: float | None = None,
    step: float | None = None,
    *,
    values: Sequence[float] | None = None,
    grid: Sequence[dict] | None = None,
    check_convergence: bool = False,
    convergence_threshold: float = 1e-06,
    tight_factor: float = 100,
    poincare: bool | dict | None = None,
    lyapunov: bool = False,
    threads: int | None = None,
    limits: dict | None = None,
    out: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], object] = True,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    t_a: float = 30,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> SweepResult: ...

def ensemble(
    samples: int | None = None,
    parameters: dict[str, dict] = ...,
    *,
    seed: int = 1,
    method: str = 'mc',
    sequence: str = 'sobol',
    replicates: int = 16,
    random_friction_field: dict | None = None,
    quantiles: Sequence[float] | None = None,
    episodes: bool = True,
    threads: int | None = None,
    limits: dict | None = None,
    out: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], object] = True,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    t_a: float = 30,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> EnsembleResult: ...

def synthesize(
    *,
    sample_rate: float = 1000,
    sigma_current: float | str = 0,
    sigma_angle: float | str = 0,
    counts_per_rev: int = 0,
    seed: int = 1,
    channels: Sequence[str] = ...,
    record_voltage: bool = False,
    quantizer: str = 'floor',
    current_gain: float = 1,
    current_offset: float = 0,
    angle_offset: float = 0,
    delay: float = 0,
    record_start: float = 0,
    time_origin: float = 0,
    sigma_voltage: float = 0,
    spike_rate: float = 0,
    spike_min: float = 0.5,
    spike_max: float = 2,
    out: str | os.PathLike[str] | None = None,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    t_a: float = 30,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> SynthesisResult: ...

def identify(
    trace: TraceLike | None = None,
    *,
    experiments: Sequence[dict] | None = None,
    channels: Sequence[str] = ...,
    use_recorded_voltage: bool = False,
    sigma_current: float | str = 'estimate',
    sigma_angle: float | str = 'estimate',
    voltage_input: str = 'auto',
    counts_per_rev: int = 0,
    quantizer: str = 'floor',
    current_gain: float = 1,
    current_offset: float = 0,
    angle_offset: float = 0,
    delay: float = 0,
    time_origin: float = ...,
    start: str = 'auto',
    fit: dict = ...,
    threads: int | None = None,
    limits: dict | None = None,
    out: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], object] = True,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> FitResult: ...

def optimize(
    family: dict | None = None,
    budget: dict | None = None,
    *,
    objective: dict = ...,
    search: dict = ...,
    sample_interval: float = 0.002,
    threads: int | None = None,
    limits: dict | None = None,
    out: str | os.PathLike[str] | None = None,
    progress: bool | Callable[[int, int], object] = True,
    l: float = 0.000188,
    r: float = 0.307,
    k_e: float = 0.0533,
    j_m: float = 0.000121,
    b_m: float = 0.0001545,
    m: float = 5,
    d: float = 0.01,
    g: float = 9.81,
    mu: float = 1,
    mu_static: float = ...,
    c_v: float = 0,
    v_stribeck: float = 0,
    stribeck_exponent: float = 2,
    friction_field: dict | None = None,
    centripetal: str = 'quadratic',
    v0: float = 4,
    v1: float = 4,
    omega_v: float = 30,
    alpha0: float = 1.5707963267948966,
    omega0: float = 0,
    c0: float = ...,
    t_a: float = 30,
    voltage: dict = ...,
    solver: dict = ...,
    description: str = '',
    **keys: Any,
) -> DesignResult: ...
