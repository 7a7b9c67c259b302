"""lagrangegen: equations of motion D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u
from a YAML description of a mechanical system.

The pipeline, one sub-package per stage:
    spec    (load and validate the YAML description)      -> Spec
    model   (symbols, bodies, energies)                    -> Model
    derivation  (D, C, G, F, B)                            -> Equations
    emit    (text, LaTeX, Python, C, C++, Octave, CasADi from Jinja templates) -> files
    cli     (the `lagrangegen` command); api (the same from Python: `lagrangegen.derive`)
"""

__version__ = "0.1.0"


def derive(source, *, right_angles: bool = False, floating_base: bool = False):
    """The equations of a system described by `source`: a path to a YAML description or a URDF,
    or the text of one (YAML, or a URDF's XML). Returns lagrangegen.api.Equations: D, C, G, F, B
    as sympy matrices, the coordinates, parameters and inputs as sympy symbols, text(), latex(),
    code(format) and module(). A bad description raises lagrangegen.errors.SpecError (its
    message names the line and column)."""
    from lagrangegen.api import derive as derived  # (here: the command line starts without sympy)

    return derived(source, right_angles=right_angles, floating_base=floating_base)
