"""The notebook inspector: ``lumen serve``'s debugger as an anywidget, fed over the widget's comm.

The front end (``inspector.js``) mounts the page's own modules (crates/serve/assets, built into
the native module) and asks the kernel for what the page asks ``lumen serve`` over HTTP: the
state, layers, probes, arrows, edits and the scene as GLB. The images are rendered by the
scene's render worker (``lumen_session``'s, a Rust thread shared by the scene's inspectors, the
GIL free meanwhile): an edit, from Python or from the widget, abandons an unfinished render and
starts the next, and the state sent is the worker's published summary, the JSON ``lumen serve``'s
``/api/state`` gives. Requests are answered on the inspector's own thread, which also passes on
what the worker publishes, so the kernel's main thread stays free.
"""

from __future__ import annotations

import collections
import hashlib
import json
import pathlib
import threading
import time
from typing import Any, Callable, List, Optional

import anywidget
import numpy as np
import traitlets

from . import _lumen
from ._lumen import SceneError

VIEWS = ("image", "3d", "split")

_FILES: Optional[list] = None
_FILES_KEY = ""


def _page_files() -> list:
    """The page's files (path, bytes), read once per process."""
    global _FILES, _FILES_KEY
    if _FILES is None:
        _FILES = _lumen.page_files()
        digest = hashlib.sha256()
        for path, data in _FILES:
            digest.update(path.encode())
            digest.update(data)
        _FILES_KEY = digest.hexdigest()[:16]
    return _FILES


class Inspector(anywidget.AnyWidget):
    """``lumen serve``'s debugger on a scene, in the notebook: ``Inspector(scene, view="image",
    layer="beauty")`` (or ``scene.inspect()``). A click pins a pixel; edits made in Python
    re-render every inspector of the scene, and edits made in the widget change the scene.

    Synced state: ``pins`` (list of ``(x, y)``), ``layer``, ``view`` (``"image"``, ``"3d"``,
    ``"split"``), ``generation`` (images the scene's render worker, shared by its inspectors,
    rendered so far) and ``error`` (the last render's or edit's error, ``""`` if none);
    ``probes`` and ``image`` are read from the scene."""

    # The text, not the path: anywidget watches a path for changes with a callback per widget
    # that is never let go, which would keep every closed inspector alive.
    _esm = pathlib.Path(__file__).with_name("inspector.js").read_text(encoding="utf-8")
    _files_key = traitlets.Unicode("").tag(sync=True)
    pins = traitlets.List(traitlets.List(traitlets.Int(), minlen=2, maxlen=2)).tag(sync=True)
    layer = traitlets.Unicode("beauty").tag(sync=True)
    view = traitlets.Unicode("image").tag(sync=True)
    generation = traitlets.Int(0).tag(sync=True)
    error = traitlets.Unicode("").tag(sync=True)

    def __init__(self, scene: Any, *, view: str = "image", layer: str = "beauty", **kwargs: Any) -> None:
        if view not in VIEWS:
            raise ValueError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        names = scene.layers
        if layer not in names:
            raise ValueError(f"no layer {layer!r}: the scene has {', '.join(names)}")
        _page_files()
        super().__init__(view=view, layer=layer, _files_key=_FILES_KEY, **kwargs)
        self._scene = scene
        self._image: Optional[np.ndarray] = None
        self._aovs: dict = {}
        self._wake = threading.Condition()
        self._requests: collections.deque = collections.deque()
        self._working = False
        self._closed = False
        self._feed = scene._native.subscribe()
        self.on_msg(self._on_msg)
        self._thread = threading.Thread(target=self._work, name="lumen-inspector", daemon=True)
        self._thread.start()

    # ---- what a script reads -----------------------------------------------------------------

    @property
    def scene(self) -> Any:
        """The scene shown."""
        return self._scene

    @property
    def image(self) -> Optional[np.ndarray]:
        """The beauty image shown (float32 (H, W, 3), ``scene.render()``'s values), or None
        before the first."""
        return self._image

    @property
    def probes(self) -> List[dict]:
        """One dict per pin, ``scene.probe(x, y)`` of the scene as it is now."""
        return [self._scene.probe(x, y) for x, y in self.pins]

    def wait(self, timeout: float = 30.0) -> bool:
        """Waits until no render is pending and what was rendered is shown (True) or
        ``timeout`` seconds pass (False)."""
        end = time.monotonic() + timeout
        native = self._scene._native
        while not self._closed:
            if not native.wait_idle(max(0.0, end - time.monotonic())):
                return False
            with self._wake:
                shown = self._wake.wait_for(
                    lambda: self._closed or not (self._feed.pending() or self._busy()),
                    max(0.0, end - time.monotonic()),
                )
            if not shown:
                return False
            # Settled unless a request answered meanwhile made the worker render again.
            if native.wait_idle(0.0):
                return True
        return True

    @traitlets.validate("view")
    def _check_view(self, proposal: Any) -> str:
        if proposal["value"] not in VIEWS:
            raise traitlets.TraitError(f"view must be one of {', '.join(VIEWS)}")
        return proposal["value"]

    @traitlets.validate("pins")
    def _check_pins(self, proposal: Any) -> list:
        w, h = self._scene.width, self._scene.height
        pins = [[int(x), int(y)] for x, y in proposal["value"]]
        for x, y in pins:
            if not (0 <= x < w and 0 <= y < h):
                raise traitlets.TraitError(f"pixel {x},{y} is outside the {w}x{h} image")
        return pins

    def close(self) -> None:
        """Stops the inspector's thread, lets go of the scene's worker (stopped with its last
        inspector) and closes the widget."""
        if not hasattr(self, "_feed"):  # refused by __init__ before it started
            return super().close()
        with self._wake:
            self._closed = True
            self._wake.notify_all()
        self._feed.wake()
        thread = getattr(self, "_thread", None)
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=5)
        self._feed.close()
        self._image = None
        self._aovs = {}
        # ipywidgets closes a widget, not the Layout widget it made for it, which would stay
        # registered (with its comm) for the life of the kernel.
        layout = getattr(self, "layout", None)
        super().close()
        if layout is not None:
            layout.close()

    # ---- the comm ----------------------------------------------------------------------------

    def _on_msg(self, _widget: Any, content: Any, buffers: Any) -> None:
        if not isinstance(content, dict) or "id" not in content:
            return
        if content.get("method") == "files":
            files = _page_files()
            self.send({"id": content["id"], "ok": True, "value": [p for p, _ in files]}, [d for _, d in files])
            return
        with self._wake:
            self._requests.append(content)
            self._wake.notify_all()
        self._feed.wake()

    def _busy(self) -> bool:
        return bool(self._requests) or self._working

    def _reply(self, request: dict, value: Any, buffers: Optional[list] = None) -> None:
        self.send({"id": request["id"], "ok": True, "value": value}, buffers or [])

    def _refuse(self, request: dict, message: str) -> None:
        self.send({"id": request["id"], "ok": False, "message": message})

    # ---- the thread --------------------------------------------------------------------------

    def _work(self) -> None:
        while True:
            self._feed.wait(1.0)
            with self._wake:
                if self._closed:
                    return
                news = self._feed.take()
                request = self._requests.popleft() if self._requests else None
                self._working = news or request is not None
            try:
                if news:
                    self._show()
                if request is not None:
                    self._answer(request)
            except Exception as e:  # the thread must live on; the widget shows the message
                if request is not None:
                    self._refuse(request, str(e))
            with self._wake:
                self._working = False
                if self._requests:
                    self._feed.wake()
                self._wake.notify_all()

    def _show(self) -> None:
        """Takes what the worker published: the image if new, the generation, the error, and
        sends the state to the page."""
        state, image = self._scene._native.shown(self.generation)
        if image is not None:
            self._image = image
            self._aovs = {}
        self.error = state["error"] or ""
        self.generation = state["generation"]
        self.send({"event": "state", "state": state})

    def _state(self) -> dict:
        """The state JSON the page's app reads: the worker's published summary
        (``lumen_session::summary::Summary``), as ``lumen serve``'s ``/api/state``."""
        state, _ = self._scene._native.shown()
        return state

    def _answer(self, request: dict) -> None:
        method, args = request.get("method"), request.get("args") or {}
        if method == "state":
            self._reply(request, self._state())
        elif method == "probe":
            self._reply(request, self._scene.probe(int(args["x"]), int(args["y"])))
        elif method == "arrows":
            self._reply(request, json.loads(self._scene._native.arrows_json(int(args["x"]), int(args["y"]))))
        elif method == "layer":
            self._layer(request, str(args["name"]))
        elif method == "scene_glb":
            self._reply(request, None, [self._scene._native.scene_glb()])
        elif method == "edit":
            try:
                # Read as `lumen serve` reads the page's `/api/edit` (lumen_session::edit_json).
                self._scene._native.edit_json(args.get("body"))
            except SceneError as e:
                message = str(e)
                # Published by the worker until the next applied edit, as a render's error is.
                self._scene._native.refuse(message)
                self._show()
                self._refuse(request, message)
                return
            self._reply(request, self._state())
        else:
            self._refuse(request, f"no method {method!r}")

    def _layer(self, request: dict, name: str) -> None:
        if self._image is None:
            self._scene._native.wait_idle(30.0)
            self._show()
        if self._image is None:
            self._refuse(request, self.error or "no image rendered yet")
            return
        if name == "beauty":
            values = self._image
        else:
            if name not in self._aovs:
                self._aovs[name] = self._scene._native.shown_layer(name)
            values = self._aovs[name]
        h, w = values.shape[:2]
        data = np.ascontiguousarray(values, dtype="<f4").tobytes()
        self._reply(request, {"width": w, "height": h, "generation": self.generation}, [data])

