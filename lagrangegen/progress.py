"""A progress line on standard error while a derivation runs, only when that is a terminal, and
only once it has run for about a second: what it is doing, and how far it is where it counts."""

from __future__ import annotations

import sys
import threading
from contextlib import contextmanager
from typing import Callable, Iterator

DELAY = 1.0  # seconds before the line appears: a short run shows nothing


def no_progress(description: str, done: int | None = None, total: int | None = None) -> None:
    """A `step` that shows nothing."""


@contextmanager
def progress(enabled: bool | None = None, delay: float = DELAY, console=None) -> Iterator[Callable[..., None]]:
    """Yields `step(description, done=None, total=None)`; on a terminal (stderr a TTY unless
    `enabled` says), a spinner with the current step, a bar of done out of total where given,
    and the time taken."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield no_progress
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    bar = Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[count]}"),
                   TimeElapsedColumn(), console=console or Console(stderr=True), transient=True)
    task = bar.add_task("starting", total=None, count="")
    lock, state = threading.Lock(), {"shown": False, "over": False}

    def show():
        with lock:
            if not state["over"]:  # never after the end
                bar.start()
                # The cursor stays visible: an interrupt may end the process without rich restoring it.
                bar.console.show_cursor(True)
                state["shown"] = True

    def step(description: str, done: int | None = None, total: int | None = None) -> None:
        bar.update(task, description=description, completed=done or 0, total=total,
                   count=f"{done}/{total}" if total else "")

    timer = threading.Timer(delay, show)
    timer.daemon = True
    timer.start()
    try:
        yield step
    finally:
        timer.cancel()
        with lock:
            state["over"] = True
            if state["shown"]:
                bar.stop()
