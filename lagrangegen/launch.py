"""The `lagrangegen` command's entry point: `--version` answered before anything else is
imported, every other command handed to the typer app of lagrangegen.cli (whose imports are
lazy too: a result found in the cache never imports sympy)."""

from __future__ import annotations

import sys


def main() -> None:
    if sys.argv[1:] == ["--version"]:
        from lagrangegen import __version__

        try:
            sys.stdout.write(f"lagrangegen {__version__}\n")
            sys.stdout.flush()
        except (OSError, ValueError, AttributeError) as error:
            sys.stderr.write(f"error: cannot write to standard output: {getattr(error, 'strerror', None) or error}\n")
            sys.exit(2)
        return
    from lagrangegen.cli import main as run

    run()
