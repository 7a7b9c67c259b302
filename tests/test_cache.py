"""The cache of finished results (lagrangegen.cache): the same bytes as a derivation, found
again only for the same description, files, options and versions, and never harmed by a
broken entry or by runs at the same time."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import lagrangegen
from conftest import SPECS
from lagrangegen import cache

SPEC = """
    name: pendulum
    coordinates: [theta]
    parameters: {m: 1.0, l: 0.5, g: 9.81}
    bodies:
      bob: {mass: m, com: [l*sin(theta), -l*cos(theta)]}
    gravity: [0, -g]
"""


def _entries() -> list[Path]:
    return sorted(p for p in cache.folder().iterdir() if not p.name.startswith(".") and p.name != cache.KEY_FILE)


@pytest.mark.parametrize("args", [(), ("--format", "latex"), ("--format", "python"), ("--digits", "3")])
def test_a_cached_result_is_byte_identical_to_a_derivation(args, write_spec, run_cli):
    path = write_spec(SPEC)
    status, fresh, _ = run_cli("derive", path, *args, "--no-cache")
    assert status == 0 and not cache.folder().exists() or not _entries()  # --no-cache writes nothing
    first = run_cli("derive", path, *args)
    assert len(_entries()) == 1
    second = run_cli("derive", path, *args)
    assert first == second == (0, fresh, "")


def test_the_cache_answers_without_deriving(write_spec, run_cli, monkeypatch):
    path = write_spec(SPEC)
    run_cli("derive", path)
    run_cli("check", path)
    import lagrangegen.derivation as derive_module

    def broken(*args, **kwargs):
        raise AssertionError("derived although cached")

    monkeypatch.setattr(derive_module, "derive_for_people", broken)
    assert run_cli("derive", path)[0] == 0
    status, out, _ = run_cli("check", path)
    assert status == 0 and out.count("  ok  ") == 7
    assert run_cli("derive", path, "--no-cache")[0] == 3  # --no-cache derives


def test_any_change_of_description_options_or_version_is_a_new_entry(write_spec, run_cli, monkeypatch):
    path = write_spec(SPEC)
    _, before, _ = run_cli("derive", path)
    path.write_text(path.read_text().replace("l: 0.5", "l: 0.25"))
    _, after, _ = run_cli("derive", path)
    assert "0.25" in after and after != before and len(_entries()) == 2
    run_cli("derive", path, "--digits", "4")
    run_cli("derive", path, "--format", "latex")
    run_cli("derive", path, "--format", "latex", "--standalone")
    assert len(_entries()) == 5
    monkeypatch.setattr(lagrangegen, "__version__", "0.0.0-other")
    _, other, _ = run_cli("derive", path)
    assert len(_entries()) == 6 and other
    monkeypatch.setattr(cache, "_own_files", lambda: "lagrangegen's code changed in place")
    run_cli("derive", path)
    assert len(_entries()) == 7


def test_a_truncated_or_altered_entry_is_derived_anew(write_spec, run_cli):
    path = write_spec(SPEC)
    _, expected, _ = run_cli("derive", path)
    [entry] = _entries()
    for damage in (lambda b: b[: len(b) // 2], lambda b: b.replace(b"theta", b"thetb"), lambda b: b"", lambda b: b"\xff" * 9):
        entry.write_bytes(damage(entry.read_bytes()))
        assert run_cli("derive", path) == (0, expected, "")
        assert run_cli("derive", path) == (0, expected, "")  # (the entry was written anew)


def test_a_changed_urdf_that_a_description_names_is_seen(tmp_path, run_cli):
    urdf = tmp_path / "arm.urdf"
    link = '<link name="{0}"><inertial><mass value="{1}"/><inertia ixx="0.1" iyy="0.1" izz="{1}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    joint = ('<joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>'
             '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    urdf.write_text(f'<robot name="r"><link name="base"/>{link.format("arm", 0.2)}{joint}</robot>')
    description = tmp_path / "robot.yaml"
    description.write_text("urdf: arm.urdf\n")
    _, before, _ = run_cli("derive", description)
    urdf.write_text(f'<robot name="r"><link name="base"/>{link.format("arm", 0.3)}{joint}</robot>')
    _, after, _ = run_cli("derive", description)
    assert "D11 = 0.2" in before and "D11 = 0.3" in after


def test_runs_at_the_same_time_share_the_cache_safely(write_spec):
    """Eight processes derive the same description at once: all print the same, and the entry left is whole."""
    path = write_spec(SPEC)
    runs = [subprocess.Popen([sys.executable, "-m", "lagrangegen", "derive", str(path)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, env=os.environ) for _ in range(8)]
    outputs = {run.communicate(timeout=120)[0] for run in runs}
    assert len(outputs) == 1 and all(run.returncode == 0 for run in runs)
    assert len(_entries()) == 1 and cache.load(_entries()[0].name, lambda entry: True) is not None
    assert not [p for p in cache.folder().iterdir() if p.name.startswith(".part-")]


def test_an_unwritable_cache_is_no_error(tmp_path, monkeypatch, run_cli):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("LAGRANGEGEN_CACHE_DIR", str(blocked / "cache"))
    status, out, err = run_cli("derive", SPECS / "spring_mass.yaml")
    assert status == 0 and out and not err
