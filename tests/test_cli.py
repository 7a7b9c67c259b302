"""The command line: text output, --output files, version."""

from __future__ import annotations

from conftest import SPECS
from lagrangegen import __version__


def test_derive_prints_readable_equations(run_cli):
    status, out, err = run_cli("derive", SPECS / "two_link_planar.yaml")
    assert status == 0, err
    assert "D11 = I1 + I2 + lc1^2*m1 + m2*(l1^2 + 2*l1*lc2*cos(q2) + lc2^2)" in out
    assert "C12 = -l1*lc2*m2*(q1' + q2')*sin(q2)" in out
    assert "G2 = g*lc2*m2*cos(q1 + q2)" in out
    assert "D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u" in out


def test_derive_writes_a_file_or_into_a_folder(run_cli, tmp_path):
    target = tmp_path / "eom.txt"
    status, out, _ = run_cli("derive", SPECS / "spring_mass.yaml", "--output", target)
    assert status == 0 and out == ""
    assert "D11 = m" in target.read_text()
    folder = tmp_path / "out"
    folder.mkdir()
    status, _, _ = run_cli("derive", SPECS / "spring_mass.yaml", "--output", folder)
    assert (folder / "spring_mass.txt").read_text() == target.read_text()
    assert [p.name for p in folder.iterdir()] == ["spring_mass.txt"]  # no temporary left behind


def test_derive_never_overwrites_its_input(run_cli, tmp_path, write_spec):
    path = write_spec((SPECS / "spring_mass.yaml").read_text())
    before = path.read_text()
    status, _, err = run_cli("derive", path, "--output", path)
    assert status == 2 and "it is the description being read" in err
    assert path.read_text() == before


def test_version_and_usage_errors(run_cli):
    status, out, _ = run_cli("--version")
    assert status == 0 and __version__ in out
    status, _, err = run_cli("derive", SPECS / "spring_mass.yaml", "--format", "pdf")
    assert status == 2 and "pdf" in err
