"""A progress line on standard error while a derivation runs, only when that is a terminal."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Callable, Iterator


@contextmanager
def progress(enabled: bool | None = None) -> Iterator[Callable[[str], None]]:
    """Yields `step(description)`; shows a spinner with the current step if stderr is a TTY."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield lambda description: None
        return
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        # The cursor stays visible: an interrupt may end the process without rich restoring it.
        bar.console.show_cursor(True)
        task = bar.add_task("starting")
        yield lambda description: bar.update(task, description=description)
