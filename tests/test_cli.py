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
    status, _, _ = run_cli("derive", SPECS / "spring_mass.yaml", "--output", f"{tmp_path}/new/")
    assert status == 0 and (tmp_path / "new" / "spring_mass.txt").exists()  # a trailing slash: a folder


def test_derive_never_overwrites_its_input(run_cli, tmp_path, write_spec):
    path = write_spec((SPECS / "spring_mass.yaml").read_text())
    before = path.read_text()
    status, _, err = run_cli("derive", path, "--output", path)
    assert status == 2 and "it is a file this run reads" in err
    assert path.read_text() == before


def test_version_and_usage_errors(run_cli):
    status, out, _ = run_cli("--version")
    assert status == 0 and __version__ in out
    status, _, err = run_cli("derive", SPECS / "spring_mass.yaml", "--format", "pdf")
    assert status == 2 and "pdf" in err


def test_every_format_through_the_command(run_cli, tmp_path):
    spec = SPECS / "two_link_planar.yaml"
    for format, names in [("latex", ["two_link_planar.tex"]), ("python", ["two_link_planar.py"]),
                          ("c", ["two_link_planar.c", "two_link_planar.h"])]:
        folder = tmp_path / format
        folder.mkdir()
        status, _, err = run_cli("derive", spec, "--format", format, "--output", folder)
        assert status == 0, err
        assert sorted(p.name for p in folder.iterdir()) == names
    status, out, _ = run_cli("derive", spec, "--format", "python")
    assert status == 0 and out.startswith('"""two_link_planar: equations of motion')
    status, out, _ = run_cli("derive", spec, "--format", "latex", "--standalone")
    assert status == 0 and out.startswith("\\documentclass")


def test_usage_errors_exit_2(run_cli, tmp_path):
    spec = SPECS / "two_link_planar.yaml"
    status, _, err = run_cli("derive", spec, "--format", "c")
    assert status == 2 and "give a folder" in err
    status, _, err = run_cli("derive", spec, "--standalone")
    assert status == 2 and "--standalone goes with --format latex" in err


def test_a_failed_multi_file_output_leaves_the_old_files(run_cli, tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "two_link_planar.h").write_text("old header")
    (folder / "two_link_planar.c").mkdir()  # the source cannot be written
    status, _, err = run_cli("derive", SPECS / "two_link_planar.yaml", "--format", "c", "--output", folder)
    assert status == 2 and "it is a folder" in err
    assert (folder / "two_link_planar.h").read_text() == "old header"
    assert sorted(p.name for p in folder.iterdir()) == ["two_link_planar.c", "two_link_planar.h"]


def test_a_rename_failing_midway_restores_what_was_replaced(tmp_path, monkeypatch):
    import os
    from lagrangegen.emit import output
    from lagrangegen.errors import SpecError
    first, second = tmp_path / "a.h", tmp_path / "b.c"
    first.write_text("old a")
    calls = []
    real_replace = os.replace

    def failing_replace(source, target):
        calls.append(target)
        if str(target) == str(second):
            raise OSError("disk full")
        return real_replace(source, target)

    monkeypatch.setattr(output.os, "replace", failing_replace)
    try:
        output.write_files({first: "new a", second: "new b"}, protected=[tmp_path / "spec.yaml"])
    except SpecError as error:
        assert "disk full" in str(error)
    else:
        raise AssertionError("the failure was not reported")
    assert first.read_text() == "old a" and not second.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.h"]


def test_progress_shows_the_step_and_how_far_after_a_second():
    import time
    from io import StringIO

    from rich.console import Console

    from lagrangegen.progress import progress

    shown = StringIO()
    with progress(enabled=True, delay=0, console=Console(file=shown, force_terminal=True, width=100)) as step:
        step("checking properties", 3, 6)
        time.sleep(0.3)
    assert "checking properties" in shown.getvalue() and "3/6" in shown.getvalue()
    quiet = StringIO()
    with progress(enabled=True, delay=5, console=Console(file=quiet, force_terminal=True, width=100)) as step:
        step("a short run")
    assert "a short run" not in quiet.getvalue()


def test_no_progress_on_a_pipe():
    """`check` of the PUMA takes more than the second after which a terminal shows progress."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "lagrangegen", "check", str(SPECS / "puma560.yaml"), "--no-cache"],
                            capture_output=True, text=True, timeout=120)
    # (exit 1: the consensus parameters' inertias are not a rigid body's, which check reports)
    assert result.returncode == 1 and result.stderr == "" and "ok" in result.stdout
    assert [line.split(":")[0] for line in result.stdout.splitlines() if "FAIL" in line] == [
        "  FAIL  inertias physical (principal moments >= 0, each at most the sum of the other two)"]
