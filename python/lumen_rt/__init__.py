"""lumen from Python: load, render, probe and edit lumen scenes.

lumen is a CPU ray caster for the five-term luminance model (emission, ambient, diffuse,
specular, transmission; directional, point and spot lights; hard shadows). This package drives
the same libraries as the ``lumen`` command line and ``lumen serve``:

>>> import lumen_rt as lumen
>>> scene = lumen.load("scenes/showcase.ron")
>>> img = scene.render()                     # numpy float32 (H, W, 3), linear, row 0 on top
>>> scene.lights["lamp"].color = (1.0, 0.9, 0.8)
>>> scene.probe(200, 170)["value"]            # what ``lumen probe --json`` says of that pixel

Images are the values of the EXR ``lumen render`` writes, bit for bit. The GIL is released while
lumen works, Ctrl-C stops a render within a second, and a process forked after a render can
render. See docs/python.md for a walkthrough.
"""

from __future__ import annotations

import json
import numbers
import os
from collections.abc import Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _lumen
from ._lumen import SceneError, write_image
from ._progress import progress_callback

if TYPE_CHECKING:  # imported when first asked for (module `__getattr__` below)
    from .inspector import Inspector

__all__ = ["Scene", "SceneError", "Inspector", "load", "write_image", "AOVS", "__version__"]
__version__: str = _lumen.__version__

# Raised by lumen with these set; the class defaults keep them readable on any instance.
SceneError.file = None
SceneError.line = None
SceneError.column = None

#: The AOV names ``render_aovs`` takes, in the order ``lumen render --aov`` lists them.
AOVS: Tuple[str, ...] = tuple(_lumen.AOVS)

Triple = Tuple[float, float, float]
PathLike = Union[str, "os.PathLike[str]"]
#: A float32 image (H, W, 3) or layer (H, W), linear, row 0 on top.
Image = npt.NDArray[np.float32]


def _define(name: str, value: Any) -> str:
    """A keyword argument as the command line's ``-D name=value``."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, (int, float, str, numbers.Real)):
        text = repr(value) if isinstance(value, float) else str(value)
    else:
        raise TypeError(f"{name}: a script parameter is a number, a bool or a str, got {type(value).__name__}")
    return f"{name}={text}"


def load(path: PathLike, *, frame: int = 0, strict: bool = False, **defines: Union[int, float, bool, str]) -> "Scene":
    """Loads the scene file at ``path`` by its kind: ``.ron``, ``.rhai`` or ``.ray``.

    Keyword arguments other than ``frame`` and ``strict`` are the script's parameters, as
    ``-D name=value`` on the command line (``count=12``). ``frame`` is the script's ``frame``
    constant; ``strict`` refuses ``.ray`` features outside lumen's model instead of warning
    (the warnings are in ``scene.warnings``). Raises ``SceneError`` with the command line's
    message, file, line and column.
    """
    return Scene._wrap(
        _lumen.load(os.fspath(path), [_define(k, v) for k, v in defines.items()], int(frame), bool(strict))
    )


def _plain(value: Any) -> Any:
    """``value`` with numpy arrays and scalars as Python lists and numbers (for ``from_dict``)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _number(field: str, value: Any) -> float:
    if isinstance(value, (str, bytes)) or not isinstance(value, (numbers.Real, np.generic)):
        raise TypeError(f"{field} needs a number, got {type(value).__name__}")
    return float(value)


def _triple(field: str, value: Any) -> Triple:
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{field} needs three numbers, got {type(value).__name__}")
    try:
        items = [float(x) for x in np.asarray(value, dtype=np.float64).reshape(-1)]
    except (TypeError, ValueError) as e:
        raise TypeError(f"{field} needs three numbers: {e}") from None
    if len(items) != 3 or np.ndim(value) != 1:
        raise ValueError(f"{field} needs three numbers (x, y, z), got {value!r}")
    return (items[0], items[1], items[2])


# The edit fields by group, (three numbers, one number), as the native session parses them.
_MATERIAL_TRIPLES, _MATERIAL_NUMBERS = _lumen.MATERIAL_FIELDS
_LIGHT_TRIPLES, _LIGHT_NUMBERS = _lumen.LIGHT_FIELDS
_CAMERA_TRIPLES, _CAMERA_NUMBERS = _lumen.CAMERA_FIELDS


def _value(field: str, value: Any, triples: Sequence[str]) -> Union[float, Triple]:
    return _triple(field, value) if field in triples else _number(field, value)


class Material:
    """One material of a scene: read and set ``emission``, ``ambient``, ``diffuse``,
    ``specular`` (colours) and ``k_spec``, ``k_trans`` (numbers). Each assignment is an edit,
    checked as a file is (``SceneError`` if invalid; the scene is then left as it was)."""

    __slots__ = ("_scene", "name")
    # The fields, read and set through `__getattr__`/`__setattr__`; declared for type checkers.
    name: str
    emission: Triple
    ambient: Triple
    diffuse: Triple
    specular: Triple
    k_spec: float
    k_trans: float

    def __init__(self, scene: "Scene", name: str) -> None:
        object.__setattr__(self, "_scene", scene)
        object.__setattr__(self, "name", name)

    def _values(self) -> dict:
        return self._scene._native.material(self.name)

    if not TYPE_CHECKING:  # the fields are declared above; an unknown one is a type error
        def __getattr__(self, field: str) -> Any:
            if field in _MATERIAL_TRIPLES or field in _MATERIAL_NUMBERS:
                return self._values()[field]
            raise AttributeError(f"a material has no field {field!r}")

    def __setattr__(self, field: str, value: Any) -> None:
        if field not in _MATERIAL_TRIPLES and field not in _MATERIAL_NUMBERS:
            raise AttributeError(f"a material has no field {field!r}")
        self._scene._native.edit_material(self.name, field, _value(field, value, _MATERIAL_TRIPLES))

    def to_dict(self) -> dict:
        """Every field, as edited."""
        return self._values()

    def __repr__(self) -> str:
        return f"Material({self.name!r}, {self._values()})"


class Materials(Mapping):
    """The scene's materials by name, in file order: ``scene.materials["red"].diffuse = ...``."""

    __slots__ = ("_scene",)

    def __init__(self, scene: "Scene") -> None:
        self._scene = scene

    def __getitem__(self, name: str) -> Material:
        if name not in self._scene._native.material_names():
            raise KeyError(name)
        return Material(self._scene, name)

    def __iter__(self) -> Iterator[str]:
        return iter(self._scene._native.material_names())

    def __len__(self) -> int:
        return len(self._scene._native.material_names())

    def __repr__(self) -> str:
        return f"Materials({list(self)})"


class Light:
    """One light of a scene. ``kind`` (``"Directional"``, ``"Point"``, ``"Spot"``) and
    ``name`` are read only; ``color``, ``position``, ``direction``, ``attenuation``,
    ``cutoff`` and ``drop_off`` (those of its kind) and ``muted`` are read and set, each
    assignment an edit checked as a file is."""

    __slots__ = ("_scene", "index")
    # The fields, read (and the settable ones set) through `__getattr__`/`__setattr__`.
    index: int
    kind: str
    name: Optional[str]
    soloed: bool
    muted: bool
    color: Triple
    position: Triple
    direction: Triple
    attenuation: Triple
    cutoff: float
    drop_off: float

    def __init__(self, scene: "Scene", index: int) -> None:
        object.__setattr__(self, "_scene", scene)
        object.__setattr__(self, "index", index)

    def _values(self) -> dict:
        return self._scene._native.lights()[self.index]

    if not TYPE_CHECKING:  # the fields are declared above; an unknown one is a type error
        def __getattr__(self, field: str) -> Any:
            values = self._values()
            if field in values:
                return values[field]
            if field in _LIGHT_TRIPLES or field in _LIGHT_NUMBERS:
                raise AttributeError(f"a {values['kind']} light has no {field}")
            raise AttributeError(f"a light has no field {field!r}")

    def __setattr__(self, field: str, value: Any) -> None:
        native = self._scene._native
        if field == "muted":
            native.mute(self.index, bool(value))
        elif field in _LIGHT_TRIPLES or field in _LIGHT_NUMBERS:
            native.edit_light(self.index, field, _value(field, value, _LIGHT_TRIPLES))
        elif field in ("kind", "name", "soloed", "index"):
            raise AttributeError(f"a light's {field} cannot be set")
        else:
            raise AttributeError(f"a light has no field {field!r}")

    def solo(self) -> None:
        """Lights only this light (``scene.lights.unsolo()`` lights them all again)."""
        self._scene._native.solo(self.index)

    def to_dict(self) -> dict:
        """Every field of its kind, as edited, with ``kind``, ``name``, ``muted``, ``soloed``."""
        return self._values()

    def __repr__(self) -> str:
        return f"Light({self.index}, {self._values()})"


class Lights(Sequence):
    """The scene's lights in file order, by index (``scene.lights[0]``) or by name
    (``scene.lights["lamp"]``)."""

    __slots__ = ("_scene",)

    def __init__(self, scene: "Scene") -> None:
        self._scene = scene

    def __getitem__(self, key: Union[int, str]) -> Light:  # type: ignore[override]
        lights = self._scene._native.lights()
        if isinstance(key, str):
            for i, light in enumerate(lights):
                if light["name"] == key:
                    return Light(self._scene, i)
            raise KeyError(key)
        index = int(np.asarray(key).item()) if isinstance(key, np.integer) else key
        if not isinstance(index, int) or isinstance(index, bool):
            raise TypeError(f"lights are found by index or name, not by {type(key).__name__}")
        if index < 0:
            index += len(lights)
        if not 0 <= index < len(lights):
            raise IndexError(f"there is no light {key} (the scene has {len(lights)})")
        return Light(self._scene, index)

    def __len__(self) -> int:
        return len(self._scene._native.lights())

    def unsolo(self) -> None:
        """Lights every unmuted light again after ``Light.solo()``."""
        self._scene._native.solo(None)

    def __repr__(self) -> str:
        return f"Lights({self._scene._native.lights()})"


class Camera:
    """The scene's camera: ``eye``, ``look_at``, ``up`` (triples) and ``fov_y`` (degrees) are
    read and set, each assignment an edit; the image size is ``scene.width``/``scene.height``."""

    __slots__ = ("_scene",)
    # The fields, read and set through `__getattr__`/`__setattr__`.
    eye: Triple
    look_at: Triple
    up: Triple
    fov_y: float

    def __init__(self, scene: "Scene") -> None:
        object.__setattr__(self, "_scene", scene)

    if not TYPE_CHECKING:  # the fields are declared above; an unknown one is a type error
        def __getattr__(self, field: str) -> Any:
            if field in _CAMERA_TRIPLES or field in _CAMERA_NUMBERS:
                return self._scene._native.camera()[field]
            raise AttributeError(f"the camera has no field {field!r}")

    def __setattr__(self, field: str, value: Any) -> None:
        if field not in _CAMERA_TRIPLES and field not in _CAMERA_NUMBERS:
            raise AttributeError(f"the camera has no field {field!r} that can be set")
        self._scene._native.edit_camera(field, _value(field, value, _CAMERA_TRIPLES))

    def to_dict(self) -> dict:
        """Every field, as edited (width and height as the file has them)."""
        return self._scene._native.camera()

    def __repr__(self) -> str:
        return f"Camera({self.to_dict()})"


def _int_or_none(name: str, value: Any) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise TypeError(f"{name} must be a whole number, got {value!r}")
    value = int(value)
    if not -(2**63) <= value < 2**63:
        raise ValueError(f"{name}: {value} is out of range")
    return value


class Scene:
    """A lumen scene kept live: its ECS world, as ``lumen serve`` keeps it.

    Make one with ``lumen_rt.load(path)`` or ``Scene.from_dict(d)``. Edits (``materials``,
    ``lights``, ``camera``, ``add_mesh``) change the scene in memory only and rebuild only what
    they touch (``rebuilds`` counts it): a material, light or camera edit never rebuilds the
    BVH. Jupyter shows a scene as its image (``_repr_png_``).
    """

    __slots__ = ("_native", "__weakref__")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("make a Scene with lumen_rt.load(path) or Scene.from_dict(d)")

    @classmethod
    def _wrap(cls, native: Any) -> "Scene":
        scene = object.__new__(cls)
        scene._native = native
        return scene

    def inspect(self, *, view: str = "image", layer: str = "beauty") -> "Inspector":
        """``lumen serve``'s debugger on this scene as a notebook widget: ``Inspector(self,
        view=view, layer=layer)``."""
        from .inspector import Inspector

        return Inspector(self, view=view, layer=layer)

    @property
    def layers(self) -> list:
        """The layer names an inspector shows: ``beauty``, the AOVs, and per light its terms
        (``diffuse.L0``, ...), as ``lumen serve``'s layer switch lists them."""
        return self._native.layer_names()

    load = staticmethod(load)

    @classmethod
    def from_dict(cls, d: Mapping, base: Optional[PathLike] = None) -> "Scene":
        """A scene from a dict mirroring the RON format (what ``to_dict`` gives): enum values
        as one-key dicts (``{"Sphere": {"center": (0, 0.5, 0), "radius": 0.5, "material":
        "red"}}``), triples as tuples or lists (numpy arrays too). It is checked as a file is;
        ``SceneError`` names the field (``objects[1] (Sphere "ball"): radius must be > 0``).
        Relative mesh paths are relative to the folder ``base`` (default: the working
        directory now)."""
        if not isinstance(d, Mapping):
            raise TypeError(f"from_dict takes a dict, got {type(d).__name__}")
        base = os.getcwd() if base is None else os.fspath(base)
        return cls._wrap(_lumen.from_dict(_plain(d), base))

    def to_dict(self) -> dict:
        """The scene as rendered now (edits applied, muted lights dark) as a dict mirroring the
        RON format; mesh paths are absolute, so ``from_dict`` renders the same image from any
        working directory."""
        return self._native.to_dict()

    def save(self, path: PathLike) -> None:
        """Writes the scene as rendered now as a RON file that ``lumen render`` renders to the
        same image (meshes from ``add_mesh`` are written inline)."""
        self._native.save(os.fspath(path))

    @property
    def width(self) -> int:
        """Image width of later renders in pixels: the camera's unless set (None: the
        camera's again). A render's own ``width=`` applies to that render only."""
        return self._native.size[0]

    @width.setter
    def width(self, value: Optional[int]) -> None:
        self._native.set_size(_int_or_none("width", value), self._native.size_override[1])

    @property
    def height(self) -> int:
        """Image height in pixels (the camera's unless set)."""
        return self._native.size[1]

    @height.setter
    def height(self, value: Optional[int]) -> None:
        self._native.set_size(self._native.size_override[0], _int_or_none("height", value))

    def render(
        self,
        *,
        spp: Optional[int] = None,
        adaptive: Optional[float] = None,
        precision: str = "f32",
        width: Optional[int] = None,
        height: Optional[int] = None,
        threads: Optional[int] = None,
        progress: Any = False,
    ) -> Image:
        """Renders the image: numpy float32 (H, W, 3), linear luminance, row 0 at the top, bit
        for bit the EXR ``lumen render`` writes with the same options (``--spp``,
        ``--adaptive``, ``--precision``, ``--width``, ``--height``, ``--threads``). The GIL is
        released meanwhile; Ctrl-C raises KeyboardInterrupt within a second and the scene
        stays usable. The array owns the render's buffer (no copy).

        ``progress=True`` shows tqdm's bar of the rows done (its widget bar in a notebook);
        ``progress=f`` calls ``f(done, total)`` (rows) a few times a second; an exception it
        raises stops the render, as Ctrl-C does."""
        report, finish = progress_callback(progress)
        try:
            return self._native.render(
                spp=_int_or_none("spp", spp),
                adaptive=None if adaptive is None else _number("adaptive", adaptive),
                precision=precision,
                width=_int_or_none("width", width),
                height=_int_or_none("height", height),
                threads=_int_or_none("threads", threads),
                progress=report,
            )
        finally:
            finish()

    def render_aovs(
        self,
        names: Sequence[str] = AOVS,
        per_light: bool = False,
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        threads: Optional[int] = None,
    ) -> dict[str, Image]:
        """Term images: a dict from names as the ``--aov`` files have them (``"diffuse"``,
        and with ``per_light`` ``"diffuse.L0"``, ...) to float32 (H, W, 3) arrays, the values
        of those EXR files bit for bit. Names: see ``AOVS``."""
        if isinstance(names, str):
            names = [names]
        return self._native.render_aovs(
            list(names),
            bool(per_light),
            width=_int_or_none("width", width),
            height=_int_or_none("height", height),
            threads=_int_or_none("threads", threads),
        )

    def probe(self, x: int, y: int, *, width: Optional[int] = None, height: Optional[int] = None) -> dict:
        """Everything the renderer computed at pixel (x, y) (column from the left, row from the
        top): the dict ``json.loads`` makes of ``lumen probe SCENE --pixel X,Y --json``."""
        return json.loads(
            self._native.probe_json(
                _int_or_none("x", x), _int_or_none("y", y), width=_int_or_none("width", width),
                height=_int_or_none("height", height)
            )
        )

    @property
    def materials(self) -> Materials:
        """The materials by name: ``scene.materials["red"].diffuse = (0.1, 0.8, 0.1)``."""
        return Materials(self)

    @property
    def lights(self) -> Lights:
        """The lights by index or name: ``scene.lights["lamp"].color = (1, 0.9, 0.8)``."""
        return Lights(self)

    @property
    def camera(self) -> Camera:
        """The camera: ``scene.camera.eye = (0, 2, 8)``."""
        return Camera(self)

    def add_mesh(
        self,
        vertices: Any,
        faces: Any,
        material: str,
        normals: Any = None,
        name: Optional[str] = None,
    ) -> None:
        """Adds a triangle mesh held in memory: ``vertices`` (N, 3) floats, ``faces`` (M, 3)
        integer indices into them (counter-clockwise seen from the front), optional per-vertex
        ``normals`` (N, 3). It is checked as an OBJ mesh is; the geometry is rebuilt once, at
        the next render."""
        v = _array("vertices", vertices)
        f = np.asarray(faces)
        if f.dtype == object or not (np.issubdtype(f.dtype, np.integer) or f.size == 0):
            raise TypeError(f"faces must be integers, got {f.dtype}")
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"faces must have shape (M, 3), got {f.shape}")
        if len(f) == 0:
            # As an OBJ file with no faces is refused.
            raise ValueError("faces: the mesh has no faces")
        if f.size and (f.min() < 0 or f.max() >= 2**32):
            raise ValueError(f"faces: indices must be in 0..{len(v)}")
        n = None if normals is None else _array("normals", normals)
        self._native.add_mesh(v, f.astype(np.int64), str(material), n, None if name is None else str(name))

    def reset(self) -> None:
        """Drops every edit: the scene as loaded."""
        self._native.reset()

    @property
    def rebuilds(self) -> dict:
        """How many times each piece of render data was built since the scene was made:
        ``{"geometry": 1, "materials": 2, "lights": 1, "camera": 1}`` (geometry is the BVH)."""
        return self._native.rebuilds

    @property
    def timings(self) -> dict:
        """The steps of the last render and what each took, in milliseconds."""
        return self._native.timings

    @property
    def warnings(self) -> list:
        """What the reader approximated or skipped (``.ray`` features outside the model)."""
        return self._native.warnings

    @property
    def path(self) -> Optional[str]:
        """The scene file, or None for a scene made from a dict."""
        return self._native.path

    def encode(self, format: str = "png", *, width: Optional[int] = None, height: Optional[int] = None,
               threads: Optional[int] = None) -> bytes:
        """The bytes ``lumen render -o OUT.png`` (or ``.exr``) writes."""
        return self._native.encode(format, width=_int_or_none("width", width),
                                   height=_int_or_none("height", height), threads=_int_or_none("threads", threads))

    def _repr_png_(self) -> bytes:
        """The PNG ``lumen render`` writes: how Jupyter shows a scene."""
        return self._native.encode("png")

    def __reduce__(self):
        # Pickled as its dict (edits applied, mesh paths absolute): a scene can go to another
        # process (multiprocessing with spawn, concurrent.futures) and render the same image.
        return (Scene.from_dict, (self.to_dict(),))

    def __repr__(self) -> str:
        w, h = self._native.size
        where = self.path if self.path is not None else "from a dict"
        return f"<lumen_rt.Scene {where} {w}x{h}>"


def _array(name: str, value: Any) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name} must be numbers: {e}") from None
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {a.shape}")
    return a


def __getattr__(name: str) -> Any:
    # The inspector needs anywidget (the `notebook` extra): imported when first asked for.
    if name == "Inspector":
        from .inspector import Inspector

        return Inspector
    raise AttributeError(f"module 'lumen_rt' has no attribute {name!r}")
