"""``Scene.render(progress=...)``: tqdm's bar (its notebook widget in Jupyter) or a callable."""

from __future__ import annotations

from typing import Any, Callable, Optional, Tuple

Report = Callable[[int, int], None]


def progress_callback(progress: Any, desc: str = "lumen") -> Tuple[Optional[Report], Callable[[], Any]]:
    """``render(progress=...)``'s argument as (the callable the render calls, what ends it)."""
    if progress is False or progress is None:
        return None, lambda: None
    if callable(progress):
        return progress, lambda: None
    if progress is not True:
        raise TypeError(f"progress is True, False or a callable(done, total), got {progress!r}")
    from tqdm.auto import tqdm

    bar = None

    def tell(done: int, total: int) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, desc=desc, unit="row")
        bar.update(done - bar.n)

    return tell, lambda: bar is not None and bar.close()
