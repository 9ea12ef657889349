"""lumen from Python: load, render, probe and edit lumen scenes (type stubs)."""

import os
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Callable, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
AOVS: Tuple[str, ...]

Triple = Tuple[float, float, float]
PathLike = Union[str, os.PathLike[str]]
Image = npt.NDArray[np.float32]

class SceneError(ValueError):
    """A scene lumen refuses; str() is the command line's message (file:line:column: ...)."""

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]

def load(path: PathLike, *, frame: int = 0, strict: bool = False, **defines: Union[int, float, bool, str]) -> Scene: ...
def write_image(path: PathLike, image: Image) -> None: ...

class Material:
    name: str
    emission: Triple
    ambient: Triple
    diffuse: Triple
    specular: Triple
    k_spec: float
    k_trans: float
    def to_dict(self) -> dict[str, Any]: ...

class Materials(Mapping[str, Material]):
    def __getitem__(self, name: str) -> Material: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...

class Light:
    index: int
    @property
    def kind(self) -> str: ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def soloed(self) -> bool: ...
    muted: bool
    color: Triple
    position: Triple
    direction: Triple
    attenuation: Triple
    cutoff: float
    drop_off: float
    def solo(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...

class Lights(Sequence[Light]):
    def __getitem__(self, key: Union[int, str]) -> Light: ...  # type: ignore[override]
    def __len__(self) -> int: ...
    def unsolo(self) -> None: ...

class Camera:
    eye: Triple
    look_at: Triple
    up: Triple
    fov_y: float
    def to_dict(self) -> dict[str, Any]: ...

class Scene:
    load = staticmethod(load)
    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base: Optional[PathLike] = None) -> Scene: ...
    def to_dict(self) -> dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    width: int
    height: int
    def render(
        self,
        *,
        spp: Optional[int] = None,
        adaptive: Optional[float] = None,
        precision: str = "f32",
        width: Optional[int] = None,
        height: Optional[int] = None,
        threads: Optional[int] = None,
        progress: Union[bool, Callable[[int, int], Any]] = False,
    ) -> Image: ...
    def render_aovs(
        self,
        names: Sequence[str] = ...,
        per_light: bool = False,
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        threads: Optional[int] = None,
    ) -> dict[str, Image]: ...
    def probe(self, x: int, y: int, *, width: Optional[int] = None, height: Optional[int] = None) -> dict[str, Any]: ...
    @property
    def materials(self) -> Materials: ...
    @property
    def lights(self) -> Lights: ...
    @property
    def camera(self) -> Camera: ...
    def add_mesh(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        material: str,
        normals: Optional[npt.ArrayLike] = None,
        name: Optional[str] = None,
    ) -> None: ...
    def reset(self) -> None: ...
    def inspect(self, *, view: str = "image", layer: str = "beauty") -> Inspector: ...
    @property
    def layers(self) -> list[str]: ...
    @property
    def rebuilds(self) -> dict[str, int]: ...
    @property
    def timings(self) -> dict[str, float]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def path(self) -> Optional[str]: ...
    def encode(
        self, format: str = "png", *, width: Optional[int] = None, height: Optional[int] = None, threads: Optional[int] = None
    ) -> bytes: ...
    def _repr_png_(self) -> bytes: ...
    def __reduce__(self) -> Tuple[Any, Tuple[dict[str, Any]]]: ...

class Inspector:
    pins: list[list[int]]
    layer: str
    view: str
    generation: int
    error: str
    def __init__(self, scene: Scene, *, view: str = "image", layer: str = "beauty") -> None: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def image(self) -> Optional[Image]: ...
    @property
    def probes(self) -> list[dict[str, Any]]: ...
    def wait(self, timeout: float = 30.0) -> bool: ...
    def close(self) -> None: ...
