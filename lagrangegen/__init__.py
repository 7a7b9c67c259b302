"""lagrangegen: equations of motion D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u
from a YAML description of a mechanical system.

The pipeline, one sub-package per stage:
    spec    (load and validate the YAML description)      -> Spec
    model   (symbols, bodies, energies)                    -> Model
    derive  (D, C, G, F, B)                                -> Equations
    emit    (text, LaTeX, Python, C from Jinja templates)  -> files
    cli     (the `lagrangegen` command)
"""

__version__ = "0.1.0"
