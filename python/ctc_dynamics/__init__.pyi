"""Type stubs of ctc_dynamics: one function per `ctc` command, returning its JSON contract."""

from os import PathLike
from typing import Any, Iterable, Mapping, Sequence, Union

Model = Union[str, PathLike[str]]
Params = Union[Mapping[str, float], str, PathLike[str]]
Overrides = Union[Mapping[str, float], Iterable[str]]
Range = Union[str, Sequence[float]]
Grid = Union[str, Sequence[float]]
Axis = Union[str, Sequence[Union[str, float]]]

__version__: str

class CtcError(ValueError):
    exit_code: int
    def __init__(self, message: str, exit_code: int = 2) -> None: ...

def models() -> list[dict[str, Any]]: ...
def params(model: Model) -> dict[str, float]: ...
def analyze(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    speeds: Grid | None = None,
    speed: float | None = None,
) -> dict[str, Any]: ...
def critical(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    range: Range | None = None,
) -> dict[str, Any]: ...
def sweep(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    param: str,
    values: Grid,
    range: Range | None = None,
) -> dict[str, Any]: ...
def map(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    x: Axis,
    y: Axis,
    variant: Iterable[Union[str, Mapping[str, float]]] | None = None,
) -> dict[str, Any]: ...
def simulate(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    speed: float | None = None,
    x0: Overrides | None = None,
    input: str | None = None,
    t_end: float | None = None,
    dt: float | None = None,
) -> dict[str, Any]: ...
def cycles(
    model: Model | None = None,
    *,
    params: Params | None = None,
    set: Overrides | None = None,
    range: Range | None = None,
    state: str | None = None,
    max_points: int | None = None,
    max_amplitude: float | None = None,
) -> dict[str, Any]: ...
