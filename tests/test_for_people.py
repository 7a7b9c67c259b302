"""Text and LaTeX at every size (issue 13): the recursive formulation's named quantities lead to
the same D, C, G; no line is longer than documented; numbers from decimals read as decimals."""

from __future__ import annotations

import re

import numpy as np
import pytest
import sympy as sp

from conftest import ALL_SPECS, SPECS, equations_of
from lagrangegen.examples import robots_folder
from lagrangegen.check import _Numeric, sample_parameters
from lagrangegen.derivation import derive_for_people
from lagrangegen.emit import latex, text
from lagrangegen.emit.presentation import presented
from lagrangegen.emit.readable import decimals
from lagrangegen.spec import load_spec
from test_latex import pdflatex


def _people(name):
    return derive_for_people(load_spec(SPECS / f"{name}.yaml"))


def _evaluated(shown, state: dict) -> dict:
    """The quantities' values in order, each from the state and those before it, as a reader would."""
    values = dict(state)
    for quantity in shown.quantities:
        values[quantity.symbol] = sp.Float(quantity.value.xreplace(values), 30)
    return values


@pytest.mark.parametrize("name", ["panda", "puma560", "scara"])
def test_the_named_quantities_lead_to_the_same_equations(name):
    """Follow the printed quantities in order (every number at the digits printed: 15) to D, C, G
    and compare with the equations evaluated directly."""
    equations = _people(name) if name == "panda" else derive_for_people(load_spec(SPECS / f"{name}.yaml"))
    shown = presented(equations, digits=15)
    model = equations.model
    rng = np.random.default_rng(3)
    values, _ = sample_parameters(equations, rng)
    numeric = _Numeric(equations, values)
    for _ in range(3):
        q, qd = rng.uniform(-np.pi, np.pi, (2, len(model.coordinates)))
        state = {**{s: sp.Float(float(v), 30) for s, v in values.items()},
                 **dict(zip(model.coordinates, map(sp.Float, q))), **dict(zip(model.velocities, map(sp.Float, qd)))}
        known = _evaluated(shown, state)
        direct = numeric.at(q[None], qd[None])
        by_symbol = {"D": direct.D[0], "C": direct.C[0], "G": direct.G[0][:, None], "B": direct.B[0]}
        for block in shown.blocks:
            if block.symbol not in by_symbol:
                continue
            for entry in block.entries:
                value = float(entry.value.xreplace(known))
                expected = by_symbol[block.symbol][entry.row - 1, (entry.column or 1) - 1]
                assert value == pytest.approx(expected, rel=1e-9, abs=1e-9), (block.symbol, entry.row, entry.column)


def test_the_panda_reads_in_named_quantities_with_short_lines(tmp_path):
    equations = _people("panda")
    assert equations.formulation == "recursive"
    output = text.render_text(equations)
    lines = output.splitlines()
    assert max(map(len, lines)) <= text.LINE_WIDTH
    assert "Quantities:" in output and "Ic2_zz" in output and "w2_x" in output
    assert not re.search(r"(?<![\d.])\d{7,}|/\d{3,}", output)  # no fractions of long integers: decimals
    document = latex.render_latex(equations, standalone=True)
    assert max(map(len, document.splitlines())) <= 250
    assert r"I^{c}_{2zz}" in document and r"\omega_{2x}" in document
    (tmp_path / "panda.tex").write_text(document)
    pdflatex(tmp_path, "panda.tex")


def test_small_systems_keep_the_textbook_form():
    assert derive_for_people(load_spec(SPECS / "two_link_planar.yaml")).formulation == "expanded"
    output = text.render_text(_people("puma560"))
    assert "Quantities:" not in output
    assert max(map(len, output.splitlines())) <= text.LINE_WIDTH


def test_numbers_from_decimals_read_as_decimals():
    x, y, z = sp.symbols("x y z")
    kept = x / 2 + 2 * y / 3 + 3 * z / 4 + sp.Rational(5, 12) * x * y
    assert decimals(kept) == kept  # the structure of a symbolic system
    shown = decimals(sp.Rational(29711, 4000000000) * x + sp.Rational(219, 10000) * y + sp.Rational(1, 5) * z)
    assert text.to_text(shown) == "7.42775e-6*x + 0.0219*y + 0.2*z"
    assert text.to_text(shown, digits=2) == "7.4e-6*x + 0.022*y + 0.2*z"
    assert latex._Printer({}).doprint(shown) == r"7.42775 \cdot 10^{-6} x + 0.0219 y + 0.2 z"
    puma = text.render_text(_people("puma560"))
    d11 = puma[puma.index("  D11 = "):puma.index("  D12 = ")]
    assert "0.00248717*cos(q5)" in d11 and not re.search(r"(?<![\d.])\d{7,}|/\d{3,}", d11)


def test_decimals_are_only_rounded():
    """The PUMA's D as shown (15 digits) equals its exact D at random states."""
    equations = equations_of(SPECS / "puma560.yaml")
    shown = presented(equations, digits=15)
    rng = np.random.default_rng(5)
    q = dict(zip(equations.model.coordinates, map(sp.Float, rng.uniform(-3, 3, 6))))
    for entry in shown.blocks[0].entries:
        exact = float(equations.D[entry.row - 1, entry.column - 1].xreplace(q))
        assert float(entry.value.xreplace(q)) == pytest.approx(exact, rel=1e-12, abs=1e-14)


def test_digits_option(run_cli):
    status, out, _ = run_cli("derive", SPECS / "puma560.yaml", "--digits", "3")
    assert status == 0 and "0.00249*cos(q5)" in out
    status, _, err = run_cli("derive", SPECS / "puma560.yaml", "--digits", "0")
    assert status == 2


@pytest.mark.parametrize("path", ALL_SPECS, ids=lambda p: p.stem)
def test_no_text_line_is_longer_than_documented(path):
    output = text.render_text(derive_for_people(load_spec(path)))
    assert max(map(len, output.splitlines())) <= text.LINE_WIDTH


def test_no_text_line_of_a_urdf_robot_is_longer_than_documented():
    """Baxter: 17 joints with long names (the q = (...) line), recursive."""
    robots = robots_folder()
    if robots is None:
        pytest.skip("example-robot-data is not installed")
    output = text.render_text(derive_for_people(load_spec(robots / "baxter_description/urdf/baxter.urdf")))
    assert max(map(len, output.splitlines())) <= text.LINE_WIDTH and "Quantities:" in output


def test_the_quantities_of_explicit_bodies_are_not_said_to_be_a_links(write_spec):
    """A planar 6-link arm of explicit bodies (relative angles) is shown in named shared terms;
    the legend says what they are, and speaks of links' own axes only where links have them."""
    from lagrangegen.examples import planar_arm

    bodies = derive_for_people(load_spec(write_spec(planar_arm(6))))
    chain = derive_for_people(load_spec(SPECS / "panda.yaml"))
    for render in (text.render_text, latex.render_latex):
        shown = render(bodies)
        assert "computed in this order" in shown and "shared term" in shown and "own axes" not in shown
        assert "those of link" in render(chain)


def test_common_factors_are_drawn_out_as_sympy_does():
    """readable's drawn_out and _collected (faster: factor_terms and collect were most of a text's
    time) give sympy's factor_terms and collect(evaluate=False) on random expanded sums."""
    from lagrangegen.emit.readable import _collected, drawn_out
    from test_trig import _random_sums
    for x, e in _random_sums(300, seed=2):
        assert drawn_out(e) == sp.factor_terms(e), e
        order = [sp.cos(x), sp.sin(x), sp.Symbol("a", real=True)]
        ours = {key: sp.Add(*terms) for key, terms in _collected(e, order).items()}
        assert ours == sp.collect(e, order, evaluate=False, exact=False), e
