"""The Python API (contract section 7): `lagrangegen.derive(path_or_text) -> Equations`, for
notebooks and scripts; the same pipeline as the command line, nothing written to disk but by
module(), which imports the generated Python from a temporary folder.

    import lagrangegen
    arm = lagrangegen.derive("specs/two_link_planar.yaml")
    arm.D                      # sympy Matrix
    arm.coordinates            # (q1, q2), sympy symbols
    files = arm.code("c")      # {"two_link_planar.h": ..., "two_link_planar.c": ...}
    model = arm.module()       # the generated numpy module, imported
    arm                        # in Jupyter: the equations as LaTeX
"""

from __future__ import annotations

import importlib.util
import tempfile
from functools import cached_property
from pathlib import Path

from lagrangegen.errors import SpecError


class Equations:
    """A derived system: its equations (for people: expanded where small, recursive where not)
    and, when code is asked for, the formulation code is made from."""

    def __init__(self, spec):
        from lagrangegen.derivation import derive_for_people

        self._spec = spec
        self._people = derive_for_people(spec)
        self.name = self._people.model.name

    def __repr__(self) -> str:
        return f"<lagrangegen.Equations of {self.name!r}: {len(self.coordinates)} coordinates>"

    # the equations, as sympy matrices
    D = property(lambda self: self._people.D, doc="The inertia matrix D(q).")
    C = property(lambda self: self._people.C, doc="The Coriolis and centrifugal matrix C(q, q').")
    G = property(lambda self: self._people.G, doc="Gravity and spring forces G(q).")
    F = property(lambda self: self._people.F, doc="Dissipative forces F(q, q').")
    B = property(lambda self: self._people.B, doc="The input matrix B(q).")

    @property
    def coordinates(self) -> tuple:
        return tuple(self._people.model.coordinates)

    @property
    def velocities(self) -> tuple:
        return tuple(self._people.model.velocities)

    @property
    def parameters(self) -> dict:
        """sympy symbol -> its default (None where the description gives none)."""
        return {p.symbol: p.default for p in self._people.model.parameters}

    @property
    def inputs(self) -> tuple:
        return tuple(u.symbol for u in self._people.model.inputs)

    @property
    def symbols(self) -> dict:
        """Every declared name -> its sympy symbol (they carry assumptions: real, and so on, so
        sp.Symbol("m") is not the equations' m; take them from here)."""
        found = [*self.coordinates, *self.velocities, *self.parameters, *self.inputs]
        return {symbol.name: symbol for symbol in found}

    # as the command line writes them
    def text(self, digits: int = 6) -> str:
        from lagrangegen.emit.text import render_text
        return render_text(self._people, digits)

    def latex(self, standalone: bool = False, digits: int = 6) -> str:
        from lagrangegen.emit.latex import render_latex
        return render_latex(self._people, standalone, digits)

    def code(self, format: str = "python", functions=None) -> dict[str, str]:
        """{file name: text} of `lagrangegen derive --format FORMAT` (python, c, cpp, octave,
        casadi, text, latex); `functions`: the names --functions takes (default all)."""
        from lagrangegen.cli import Format, _render
        from lagrangegen.spec.schema import Name

        try:
            chosen = Format(format)
        except ValueError:
            raise ValueError(f"unknown format {format!r}; the formats are {', '.join(f.value for f in Format)}") from None
        if chosen in (Format.text, Format.latex):
            return _render(self._people, chosen, False)
        equations = self._for_code if functions is None else self._selected(tuple(Name(f, None) for f in functions))
        return _render(equations, chosen, False)

    def module(self):
        """The generated Python module (numpy only), imported from a temporary folder."""
        (name, text), = self.code("python").items()
        folder = Path(tempfile.mkdtemp(prefix="lagrangegen-"))
        path = folder / name
        path.write_text(text)
        spec = importlib.util.spec_from_file_location(self.name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    def _repr_latex_(self) -> str:
        """Jupyter shows the system as its matrix form and the entries (the LaTeX fragment)."""
        return self.latex()

    @cached_property
    def _for_code(self):
        return self._selected(self._spec.functions)  # (those the description's functions: key names)

    def _selected(self, functions: tuple):
        from lagrangegen.derivation import derive_for_code
        return derive_for_code(self._spec, functions=functions)


def derive(source, right_angles: bool = False, floating_base: bool = False) -> Equations:
    """lagrangegen.derive: `source` a path (str or Path) to a description or URDF, or its text."""
    from lagrangegen.spec import load_spec

    path, data = _source(source)
    return Equations(load_spec(path, right_angles, data, floating_base))


def _source(source) -> tuple[Path, bytes | None]:
    """(the path the messages name, the bytes where `source` is the text itself)."""
    if isinstance(source, Path):
        return source, None
    if not isinstance(source, str):
        raise TypeError(f"lagrangegen.derive takes a path or the text of a description, not {type(source).__name__}")
    looks_like_text = "\n" in source or source.lstrip().startswith(("<", "{"))
    if not looks_like_text and Path(source).exists():
        return Path(source), None
    if not looks_like_text:
        raise SpecError(None, f"{source}: no such file (give a path, or the text of a description)")
    urdf = source.lstrip().startswith("<")
    return Path("<text>.urdf" if urdf else "<text>.yaml"), source.encode("utf-8")
