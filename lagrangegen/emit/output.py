"""Writing generated files: all or nothing, each atomically (a temporary file, then rename),
so an error never leaves a half-written file and an existing output is only ever replaced whole."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from lagrangegen.errors import SpecError


def destinations(output: Path, files: dict[str, str]) -> dict[Path, str]:
    """Where each generated file goes: into `output` as a folder, or to `output` as a file when
    there is one file and `output` is not an existing folder nor written with a trailing slash."""
    as_folder = output.is_dir() or str(output).endswith(os.sep) or len(files) > 1
    if as_folder:
        return {output / name: text for name, text in files.items()}
    (text,) = files.values()
    return {output: text}


def write_files(targets: dict[Path, str], protected: Path) -> None:
    """Write every target, or none: temporaries first, renames only once all are written."""
    protected = protected.resolve()
    for path in targets:
        if path.resolve() == protected:
            raise SpecError(None, f"refusing to write {path}: it is the description being read")
    temporaries: list[tuple[str, Path]] = []
    try:
        for path, text in targets.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            temporaries.append((temporary, path))
            with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
                stream.write(text)
        for temporary, path in temporaries:
            os.replace(temporary, path)
    except OSError as exc:
        raise SpecError(None, f"cannot write the output: {exc}") from None
    finally:
        for temporary, _ in temporaries:
            if os.path.exists(temporary):
                os.unlink(temporary)
