"""The LaTeX compiles with pdflatex, standalone and as a fragment, and uses textbook notation."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from conftest import (ALL_SPECS, ARMED_SATELLITE, CONSTRAINED_SPECS, FREE_FLYER_SPECS, SPECS, equations_of, require_tool,
                      sweep)
from lagrangegen.derivation import derive_for_people
from lagrangegen.emit.escape import latex_text
from lagrangegen.emit.latex import _dotted, _lines, _Printer, LINE_WIDTH, _visible_width, render_latex
from lagrangegen.spec import load_spec

MINIMAL_DOCUMENT = "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\begin{{document}}\n\\input{{{name}}}\n\\end{{document}}\n"


def pdflatex(folder, name):
    result = subprocess.run([require_tool("pdflatex"), "-halt-on-error", "-interaction=nonstopmode", name],
                            cwd=folder, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-3000:]
    assert (folder / name).with_suffix(".pdf").exists()


def _overfull(folder, name) -> list[str]:
    log = (folder / name).with_suffix(".log").read_text(errors="replace")
    return [line for line in log.splitlines() if line.startswith("Overfull \\hbox")]


# The systems a new user tried (issue 14), symbolic: their entries are the longest.
FURUTA = """
name: furuta
coordinates: [q1, q2]
parameters: {m1: null, lc1: null, I1x: null, I1y: null, I1z: null, L1: null, m2: null, lc2: null,
             Jxx: null, Jyy: null, Jzz: null, g: 9.81}
gravity: [0, 0, -g]
inputs: {tau: q1}
bodies:
  arm:
    joint: {type: revolute, coordinate: q1, axis: [0, 0, 1]}
    mass: m1
    com: [lc1, 0, 0]
    inertia: [I1x, I1y, I1z]
  pendulum:
    parent: arm
    joint: {type: continuous, coordinate: q2, axis: [1, 0, 0], origin: {xyz: [L1, 0, 0]}}
    mass: m2
    com: [0, 0, -lc2]
    inertia: [Jxx, Jyy, Jzz]
"""
TOP = """
name: heavy_top
coordinates: [phi, theta, psi]
parameters: {m: null, l: null, A: null, Cz: null, g: 9.81}
gravity: [0, 0, -g]
bodies:
  top:
    mass: m
    com: [l*sin(theta)*sin(phi), -l*sin(theta)*cos(phi), l*cos(theta)]
    rotation: [[z, phi], [x, theta], [z, psi]]
    inertia: [A, A, Cz]
"""
ARM_WITH_MOTORS = """
name: arm3_motors
parameters: {a1: null, a2: null, a3: null, m1: null, m2: null, m3: null, J1: null, J2: null, J3: null,
             Jm: null, N1: null, N2: null, N3: null, g: 9.81}
chain:
  convention: dh
  links:
    - {joint: revolute, coordinate: q1, a: a1, mass: m1, com: [-a1/2, 0, 0], inertia: [J1, J1, J1],
       motor: {inertia: Jm, ratio: N1}}
    - {joint: revolute, coordinate: q2, a: a2, mass: m2, com: [-a2/2, 0, 0], inertia: [J2, J2, J2],
       motor: {inertia: Jm, ratio: N2}}
    - {joint: revolute, coordinate: q3, a: a3, mass: m3, com: [-a3/2, 0, 0], inertia: [J3, J3, J3],
       motor: {inertia: Jm, ratio: N3}}
"""
# A free-flyer with eight joints of long names (its v breaks across lines)
LONG_FREE_FLYER = "name: long_flyer\ncoordinates: [" + ", ".join(f"shoulder_pitch_joint_{k}" for k in range(8)) + "]\n" + \
    "parameters: {m: 1.0}\nbodies:\n  hub: {joint: {type: floating}, mass: m, inertia: [1, 1.5, 2]}\n" + "".join(
        f"  link{k}: {{parent: {'hub' if k == 0 else f'link{k - 1}'}, joint: {{type: revolute, coordinate: "
        f"shoulder_pitch_joint_{k}, axis: [0, 1, 0], origin: {{xyz: [0.1, 0, 0]}}}}, mass: m, com: [0.05, 0, 0], "
        f"inertia: [0.01, 0.01, 0.01]}}\n" for k in range(8))
ARTIFACTS = Path(__file__).resolve().parent.parent / "artifacts"  # page 1 of some PDFs, kept by CI


def _systems():
    import textwrap
    from test_constraints import CARTESIAN_PENDULUM  # with multipliers (issue 24), as the specs' mechanisms
    return [(p.stem, p) for p in ALL_SPECS + CONSTRAINED_SPECS + FREE_FLYER_SPECS] + [
        ("armed_satellite", ARMED_SATELLITE),  # (in v, with the recursion's quantities)
        ("long_free_flyer", LONG_FREE_FLYER),  # (its v, long names, fills more than a line)
        ("furuta", FURUTA), ("heavy_top", TOP), ("arm3_motors", ARM_WITH_MOTORS),
        ("cartesian_pendulum", textwrap.dedent(CARTESIAN_PENDULUM))]


# (the robots and the five-bar, a pdflatex run of 6-15 s each, in the long sweep; the cases kept
# have the same kinds of blocks: matrices, named quantities, multipliers, a free-flyer's v)
@pytest.mark.parametrize("name, source", sweep(_systems(), left_out={"puma560", "delta", "panda", "rx90", "five_bar"}),
                         ids=lambda x: x if isinstance(x, str) and "\n" not in x else "")
def test_latex_compiles_standalone_and_as_fragment_and_fits_the_page(name, source, tmp_path):
    """pdflatex's log has no overfull line: every entry fits the text width of an article."""
    path = source if isinstance(source, Path) else tmp_path / f"{name}.yaml"
    if not isinstance(source, Path):
        path.write_text(source)
    eq = derive_for_people(load_spec(path))
    (tmp_path / f"{name}_doc.tex").write_text(render_latex(eq, standalone=True))
    pdflatex(tmp_path, f"{name}_doc.tex")
    assert _overfull(tmp_path, f"{name}_doc.tex") == []
    (tmp_path / f"{name}.tex").write_text(render_latex(eq))
    (tmp_path / "notes.tex").write_text(MINIMAL_DOCUMENT.format(name=name))
    pdflatex(tmp_path, "notes.tex")
    assert _overfull(tmp_path, "notes.tex") == []
    if name in ("two_link_planar", "furuta"):  # to look at: CI keeps artifacts/
        ARTIFACTS.mkdir(exist_ok=True)
        subprocess.run([require_tool("pdftoppm"), "-png", "-r", "80", "-f", "1", "-l", "1", "-singlefile",
                        str(tmp_path / f"{name}_doc.pdf"), str(ARTIFACTS / f"{name}_page1")], check=True, timeout=60)
        assert (ARTIFACTS / f"{name}_page1.png").stat().st_size > 10_000


def test_long_equations_come_in_displays_that_pdflatex_can_hold(monkeypatch, tmp_path):
    """TeX reads a whole align* before it typesets it: the 101 joints of example-robot-data's
    TIAGo dual (30,000 lines of quantities) overflowed pdflatex's memory in one. Split at
    DISPLAY_LINES lines (here 9), the PUMA's displays hold at most 9 lines each (and the line
    saying the other entries are zero), an entry
    broken across two goes on without its label, nothing is lost, and it compiles."""
    import lagrangegen.emit.latex as latex

    equations = equations_of(SPECS / "puma560.yaml")
    whole = render_latex(equations, standalone=True)
    monkeypatch.setattr(latex, "DISPLAY_LINES", 9)
    split = render_latex(equations, standalone=True)
    bodies = split.split("\\begin{align*}\n")[1:]
    assert len(bodies) > 2 * whole.count("\\begin{align*}")
    held = [body[:body.index("\\end{align*}")].replace("\\text{otherwise}\n", "") for body in bodies]
    assert max(body.count("\n") for body in held) == 9  # (the line "= 0 otherwise" after them)
    continued = [body for body in bodies if body.startswith("&\\quad ")]
    assert continued  # an entry split between displays
    lines = lambda text: [line.rstrip(" \\") for line in text.splitlines() if "align*" not in line]
    assert lines(split) == lines(whole)
    (tmp_path / "puma.tex").write_text(split)
    pdflatex(tmp_path, "puma.tex")
    assert _overfull(tmp_path, "puma.tex") == []


def test_q_and_u_of_many_coordinates_are_rows_that_fit_the_page(tmp_path):
    """A column of 101 entries (the TIAGo dual's q) is taller than a page: past MATRIX_ROWS
    entries q and u are written as transposed rows broken between entries."""
    from lagrangegen.emit.latex import MATRIX_ROWS

    n = MATRIX_ROWS + 2
    path = tmp_path / "springs.yaml"
    path.write_text("name: springs\n"
                    f"coordinates: [{', '.join(f'x{i}' for i in range(1, n + 1))}]\n"
                    "parameters: {m: 1.0, k: 2.0}\n"
                    f"kinetic: [{', '.join(f'm/2*dot(x{i})**2' for i in range(1, n + 1))}]\n"
                    f"potential: [{', '.join(f'k/2*(x{i} - x{i - 1})**2' for i in range(2, n + 1))}]\n"
                    f"inputs: {{{', '.join(f'force{i}: x{i}' for i in range(1, n + 1))}}}\n")
    text = render_latex(derive_for_people(load_spec(path)), standalone=True)
    assert "pmatrix" not in text and text.count("\\bigr)^{T}") == 2
    assert "x_{1},\\ x_{2}," in text and f"x_{{{n}}}\\bigr)^{{T}}," in text
    (tmp_path / "springs.tex").write_text(text)
    pdflatex(tmp_path, "springs.tex")
    log = (tmp_path / "springs.log").read_text(errors="replace")
    assert "Overfull" not in log


def test_two_link_arm_reads_like_the_textbook():
    text = render_latex(equations_of(SPECS / "two_link_planar.yaml"))
    assert (r"d_{11} &= I_{1} + I_{2} + l_{c1}^{2} m_{1} + m_{2} \left(l_{1}^{2} + 2 l_{1} l_{c2} \cos {q_{2}}"
            r" + l_{c2}^{2}\right)") in text
    assert r"d_{12} = d_{21} &= I_{2} + m_{2} \left(l_{1} l_{c2} \cos {q_{2}} + l_{c2}^{2}\right)" in text
    assert r"c_{12} &= - l_{1} l_{c2} m_{2} \left(\dot{q}_{1} + \dot{q}_{2}\right) \sin {q_{2}}" in text
    assert r"D(q)\,\ddot{q} + C(q,\dot{q})\,\dot{q} + G(q) + F(q,\dot{q}) = B(q)\,u" in text
    assert r"\begin{document}" not in text


def test_greek_names_and_dots():
    assert _dotted("theta_m", 1) == r"\dot{\theta}_{m}"
    assert _dotted("q1", 2) == r"\ddot{q}_{1}"
    text = render_latex(equations_of(SPECS / "single_link_gearbox.yaml"))
    assert r"\dot{\theta}_{m}" in text and r"\sin{\left(\frac{\theta_{m}}{n} \right)}" in text


def test_long_entries_are_broken_between_terms():
    import sympy as sp
    symbols = sp.symbols("a0:30", real=True)
    long_sum = sum(s * sp.cos(s) for s in symbols)
    lines = _lines(_Printer({}), long_sum)
    assert len(lines) > 3
    assert all(_visible_width(line) <= LINE_WIDTH + 20 for line in lines)
    assert " ".join(lines).count("+") == 29


def test_a_sum_broken_off_a_product_keeps_its_brackets():
    """(a + b) (c + ...) too wide for a line: the sum that is not broken stays in brackets. The
    TIAGo dual's LaTeX had `+ - 0.258819 sin(q) + 0.965926 cos(q) \\, \\cdot \\bigl(...`, which reads
    as a sum, not a product."""
    import sympy as sp
    q, t1, t2, t3 = sp.symbols("hand_right_ring_abd_joint t1 t2 t3")
    short = -0.258819 * sp.sin(q) + 0.965926 * sp.cos(q)
    long_sum = t1 * sp.sin(q) + t2 * sp.cos(q) + t3 * sp.sin(q) * sp.cos(q) + t1 * t2 * t3
    for term in (short * long_sum, t1 * t2 * short * long_sum):
        text = " ".join(_lines(_Printer({}), term, 40))
        assert "\\bigl(" in text and "\\left(- 0.258819" in text, text


def test_description_text_cannot_inject_latex():
    assert latex_text(r"\input{/etc/passwd} $x$ 50% a_b") == r"\textbackslash{}input\{/etc/passwd\} \$x\$ 50\% a\_b"


LECTURE_SPECS = ["spring_mass", "belt_drive_rigid", "belt_drive_flexible", "single_link_gearbox", "two_link_planar"]


@pytest.mark.parametrize("name", sweep(LECTURE_SPECS + ["cart_pole", "double_pendulum", "spherical_pendulum", "quadrotor"],
                                       left_out={"quadrotor"}))
def test_the_derivation_step_by_step_is_lagranges_and_fits_the_page(name, tmp_path):
    """--steps derives T, V, R, L and each Euler-Lagrange equation from the bodies, the long way:
    its equations must be D q'' + C q' + G + F = B u, and its LaTeX must fit the page."""
    import sympy as sp

    from lagrangegen.emit.steps import derivation_steps
    from lagrangegen.model.namespace import acceleration_symbol

    eq = derive_for_people(load_spec(SPECS / f"{name}.yaml"))
    model = eq.model
    qdd = sp.Matrix([acceleration_symbol(q) for q in model.coordinates])
    lhs = eq.D * qdd + eq.C * sp.Matrix(model.velocities) + eq.G + eq.F
    rhs = eq.B * sp.Matrix([u.symbol for u in model.inputs]) if model.inputs else sp.zeros(len(qdd), 1)
    equations = [row for step in derivation_steps(eq, 17) for row in step.rows if row.kind == "EL"]
    assert len(equations) == len(qdd)
    exact = lambda e: sp.nsimplify(e, rational=True)  # (the decimals shown carry 17 digits)
    for k, row in enumerate(equations):
        assert sp.simplify(exact(row.value) - exact(lhs[k])) == 0, (name, k)
        assert sp.simplify(exact(row.right) - exact(rhs[k])) == 0, (name, k)
    (tmp_path / f"{name}.tex").write_text(render_latex(eq, standalone=True, steps=True))
    pdflatex(tmp_path, f"{name}.tex")
    assert _overfull(tmp_path, f"{name}.tex") == []


def test_steps_beyond_the_limit_say_so(run_cli):
    status, _, err = run_cli("derive", SPECS / "panda.yaml", "--steps")
    from lagrangegen.emit.steps import MAX_COORDINATES
    assert status == 2 and f"at most {MAX_COORDINATES} coordinates" in err
    status, _, err = run_cli("derive", SPECS / "two_link_planar.yaml", "--steps", "--format", "c", "-o", "/tmp/x/")
    assert status == 2 and "--steps" in err
    status, out, _ = run_cli("derive", SPECS / "two_link_planar.yaml", "--steps")
    assert status == 0 and "  dL/dq1' = " in out and "  tau2 = " in out and "  y_link2' = " in out


def test_every_kind_of_named_quantity_has_a_latex_head():
    from lagrangegen.derivation.spatial import MEANINGS
    from lagrangegen.emit.latex import _HEADS
    assert set(MEANINGS) <= set(_HEADS)


def test_a_free_flyer_reads_in_its_velocities():
    """The tennis racket (a free body): the equations in v, written out as a textbook prints a
    free body's (no recursion quantities), v's entries v_x ... omega_z, the titles in v."""
    latex = render_latex(derive_for_people(load_spec(SPECS / "tennis_racket.yaml")))
    assert r"D(q)\,\dot{v} + C(q,v)\,v + G(q) + F(q,v) = 0" in latex and r"\ddot{q}" not in latex
    assert r"$v = (v_{x},\allowbreak v_{y},\allowbreak v_{z},\allowbreak \omega_{x}" in latex  # (inline: it breaks)
    assert r"c_{12} &= - m \omega_{z}" in latex and "t_{1}" not in latex
    assert r"Coriolis and centrifugal matrix $C(q,v)$" in latex and r"\dot{\mathit{racket}}" not in latex


def test_prose_typesets_names_and_the_standalone_file_says_what_it_is(run_cli):
    status, out, _ = run_cli("derive", SPECS / "double_pendulum.yaml", "--format", "latex", "--steps", "--no-cache")
    assert status == 0 and r"The Euler-Lagrange equation of $\theta_{1}$:" in out and "equation of theta1" not in out
    status, out, _ = run_cli("derive", SPECS / "two_link_planar.yaml", "--format", "latex", "--standalone", "--no-cache")
    assert status == 0 and "% A whole document" in out and "% A fragment" not in out
    status, out, _ = run_cli("derive", SPECS / "two_link_planar.yaml", "--format", "latex", "--no-cache")
    assert status == 0 and "% A fragment" in out
