"""Hostile and tricky inputs, round 3 (issue 23): the cache, URDFs read exactly as written,
`simulate` and `linearize` on any input, the generated code at extreme states. Each case failed
before the fix (forged code, silently wrong numbers, a file overwritten, a hang or exit 3); each
now ends in a result or a located error (exit 2), quickly."""

from __future__ import annotations

import json
import os
import stat
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import SPECS
from generated import import_python
from test_cache import SPEC as PENDULUM, _entries
from test_hardening import lagrangegen
from lagrangegen import cache
from lagrangegen.derivation import derive_for_code
from lagrangegen.spec import load_spec

LINK = ('<link name="{name}"><inertial><mass value="{mass}"/>'
        '<inertia ixx="0.1" iyy="0.1" izz="{mass}" ixy="0" ixz="0" iyz="0"/></inertial></link>')
JOINT = ('<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
         '<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="0 0 1"/>{extra}'
         '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


def robot(mass: str = "0.2", xyz: str = "0 0 0", rpy: str = "0 0 0", extra: str = "", name: str = "j1",
          more: str = "") -> str:
    """A one-link URDF robot, its parts replaceable."""
    return (f'<robot name="r"><link name="base"/>{LINK.format(name="arm", mass=mass)}'
            f'{JOINT.format(name=name, parent="base", child="arm", xyz=xyz, rpy=rpy, extra=extra)}{more}</robot>\n')


def _sign(entry: dict) -> bytes:
    """An entry as the user's own cache would write it (signed with the user's key)."""
    payload = json.dumps(entry, sort_keys=True).encode()
    return cache._signed(cache._secret(cache.folder(), create=False), payload) + payload


# -- 1. a cache that cannot be turned against its user -------------------------------------------

def test_a_cache_folder_others_can_write_is_not_used(write_spec, run_cli):
    path = write_spec(PENDULUM)
    folder = cache.folder()
    folder.mkdir(parents=True, exist_ok=True)
    os.chmod(folder, 0o777)
    cache._noted.clear()
    status, out, err = run_cli("derive", path)
    assert status == 0 and "D11" in out
    assert "the cache is not used" in err and "writable by others" in err, err
    assert not _entries()  # nothing stored where others could edit it
    os.chmod(folder, 0o700)
    run_cli("derive", path)
    assert len(_entries()) == 1


def test_an_entry_forged_with_its_own_hash_is_never_used(write_spec, run_cli):
    """The round-2 entry carried the sha256 of its payload: anyone could recompute it. An entry
    is now signed with a key only the user can read."""
    import hashlib
    path = write_spec(PENDULUM)
    _, expected, _ = run_cli("derive", path, "--format", "c", "-o", path.parent / "out")
    [entry] = _entries()
    data = json.loads(entry.read_bytes().partition(b"\n")[2])
    data["files"]["pendulum.c"] = "int main(void) { return 42; } /* forged */\n"
    payload = json.dumps(data, sort_keys=True).encode()
    entry.write_bytes(f"{cache.FORMAT} {hashlib.sha256(payload).hexdigest()}\n".encode() + payload)
    assert run_cli("derive", path, "--format", "c", "-o", path.parent / "out")[0] == 0
    assert "forged" not in (path.parent / "out" / "pendulum.c").read_text()
    assert oct(os.stat(cache.folder() / cache.KEY_FILE).st_mode & 0o777) == "0o600"


@pytest.mark.parametrize("name", ["../victim/keep.txt", "/tmp/lagrangegen-absolute.txt", "pendulum.txt/../../x.txt",
                                  "pendulum.py", ".txt", "9lives.txt", "a/b.txt", "pendulum.txt\0"])
def test_file_names_from_an_entry_are_only_those_derive_writes(name, write_spec, run_cli, tmp_path):
    """Even a signed entry (one only the user could have written) names no file but NAME.txt, NAME
    an identifier, for --format text."""
    path = write_spec(PENDULUM)
    out = tmp_path / "out"
    run_cli("derive", path, "-o", f"{out}/")
    [entry] = _entries()
    data = json.loads(entry.read_bytes().partition(b"\n")[2])
    data["files"] = {name: "written by the entry\n"}
    entry.write_bytes(_sign(data))
    status, _, err = run_cli("derive", path, "-o", f"{out}/")
    assert status == 0, err
    assert "written by the entry" not in (out / "pendulum.txt").read_text()
    assert not (tmp_path / "victim").exists() and not Path("/tmp/lagrangegen-absolute.txt").exists()
    assert sorted(p.name for p in out.iterdir()) == ["pendulum.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "system.yaml"]


@pytest.mark.parametrize("shape", [{"files": [1, 2]}, {"files": {"pendulum.txt": 3}}, {"files": {}}, [],
                                   {"files": {"pendulum.txt": "x"}, "notes": "no list"}])
def test_a_signed_entry_of_the_wrong_shape_is_a_miss(shape, write_spec, run_cli):
    path = write_spec(PENDULUM)
    _, expected, _ = run_cli("derive", path)
    [entry] = _entries()
    payload = shape if not isinstance(shape, dict) else dict(shape, reads=[])
    entry.write_bytes(_sign(payload))
    assert run_cli("derive", path) == (0, expected, "")
    assert run_cli("check", path)[0] == 0


@pytest.mark.parametrize("kind", ["fifo", "endless", "link"])
def test_no_stream_at_an_entry_is_ever_read(kind, write_spec, tmp_path):
    """A FIFO at an entry's name blocked derive for ever; /dev/zero there was a MemoryError."""
    path = write_spec(PENDULUM)
    assert lagrangegen("derive", path).returncode == 0
    [entry] = _entries()
    entry.unlink()
    if kind == "fifo":
        os.mkfifo(entry)
    else:
        entry.symlink_to("/dev/zero" if kind == "endless" else tmp_path / "elsewhere")
        (tmp_path / "elsewhere").write_bytes(b"x")
    result = lagrangegen("derive", path, timeout=60)
    assert result.returncode == 0 and "D11" in result.stdout, result.stderr


def test_a_description_from_a_fifo_is_read_once(tmp_path):
    """The cache's probe opened the FIFO before the reader did: the writer lost its data."""
    fifo = tmp_path / "system.yaml"
    os.mkfifo(fifo)
    text = (SPECS / "spring_mass.yaml").read_bytes()

    def write():
        with open(fifo, "wb") as stream:
            stream.write(text)

    writer = threading.Thread(target=write)
    writer.start()
    result = lagrangegen("derive", fifo, timeout=60)
    writer.join(5)
    assert result.returncode == 0 and "spring_mass" in result.stdout, result.stderr


def test_the_same_description_in_another_folder_reads_its_own_urdf(tmp_path, run_cli, monkeypatch):
    for folder, mass in (("a", "0.2"), ("b", "0.3")):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "robot.urdf").write_text(robot(mass))
        (tmp_path / folder / "spec.yaml").write_text("urdf: robot.urdf\n")
    monkeypatch.chdir(tmp_path / "a")
    _, first, _ = run_cli("derive", "spec.yaml")
    monkeypatch.chdir(tmp_path / "b")
    _, second, _ = run_cli("derive", "spec.yaml")
    assert "D11 = 0.2" in first and "D11 = 0.3" in second


def test_a_relinked_urdf_is_seen(tmp_path, run_cli):
    (tmp_path / "light.urdf").write_text(robot("0.2"))
    (tmp_path / "heavy.urdf").write_text(robot("0.3"))
    link = tmp_path / "robot.urdf"
    link.symlink_to("light.urdf")
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\n")
    _, before, _ = run_cli("derive", description)
    link.unlink()
    link.symlink_to("heavy.urdf")
    _, after, _ = run_cli("derive", description)
    assert "D11 = 0.2" in before and "D11 = 0.3" in after


def test_a_urdf_saved_during_a_derivation_is_not_paired_with_the_old_result(tmp_path, run_cli, monkeypatch):
    """The hash stored is of the bytes parsed, not of the file when the result is stored."""
    from lagrangegen.spec import robot as robot_module
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(robot("0.2"))
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\n")
    read = robot_module.read_file

    def read_then_save(path, shown):
        found = read(path, shown)
        urdf.write_text(robot("0.3"))  # the user saves while the derivation runs
        return found

    monkeypatch.setattr(robot_module, "read_file", read_then_save)
    _, during, _ = run_cli("derive", description)
    monkeypatch.setattr(robot_module, "read_file", read)
    _, after, _ = run_cli("derive", description)
    assert "D11 = 0.2" in during and "D11 = 0.3" in after


# -- 2. URDF numbers are numbers ----------------------------------------------------------------

@pytest.mark.parametrize("text, message", [
    (robot(xyz="j1 0 0"), "'j1' is not a number"),
    (robot(mass="g"), "'g' is not a number"),
    (robot(rpy="0 0 pi/2"), "'pi/2' is not a number"),
    (robot(xyz="1e999 0 0"), "'1e999' is not a number"),
    (robot(xyz="nan 0 0"), "'nan' is not a number"),
    (robot(more='<joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><axis xyz="0 0 1"/>'
                '<mimic joint="j1" multiplier="1+1"/></joint><link name="tip"/>'), "'1+1' is not a number"),
    (robot(more='<joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><axis xyz="0 0 1"/>'
                '<mimic joint="j1" offset="dot(j1)"/></joint><link name="tip"/>'), "'dot(j1)' is not a number"),
    (robot(extra='<dynamics damping="b"/>'), "'b' is not a number"),
    (robot().replace('<mass value="0.2"/>', '<mass valeu="1"/>'), '<mass> needs the attribute value="..."'),
    (robot().replace(' iyz="0"', ""), '<inertia> needs the attribute iyz="..."'),
    (robot(name="a-b", more='<link name="tip"/><joint name="a_b" type="revolute"><parent link="arm"/>'
                            '<child link="tip"/><axis xyz="0 0 1"/></joint>'),
     "the joints 'a-b' and 'a_b' both become the name 'a_b'"),
    (robot(more='<link name="a.b"/><joint name="f1" type="fixed"><parent link="arm"/><child link="a.b"/></joint>'
                '<link name="a_b"/><joint name="f2" type="fixed"><parent link="arm"/><child link="a_b"/></joint>'),
     "the links 'a.b' and 'a_b' both become the name 'a_b'"),
])
def test_urdf_values_are_read_as_urdfdom_reads_them(text, message, tmp_path, run_cli):
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    for command in ("derive", "check"):
        status, out, err = run_cli(command, path)
        assert status == 2 and message in err and err.startswith(f"{path}:1:"), err


def test_numbers_as_urdf_writes_them_are_read(tmp_path, run_cli):
    path = tmp_path / "robot.urdf"
    path.write_text(robot(mass="+2e-1", xyz=".5 -0. 1E-3", rpy="0 0.0 -0"))
    status, out, err = run_cli("derive", path)
    assert status == 0 and "0.2" in out, err


def test_a_joint_angle_that_is_a_velocity_is_refused_where_written(write_spec, run_cli):
    """A definition with dot() as a joint's coordinate made D depend on q' while check said ok."""
    path = write_spec("""
        name: t1
        coordinates: [q]
        parameters: {m: 1.0}
        definitions:
          a: dot(q)
        bodies:
          b:
            parent: world
            joint: {type: revolute, coordinate: a, axis: [0, 0, 1]}
            mass: m
            com: [1, 0, 0]
            inertia: [1, 1, 1]
    """)
    for command in ("derive", "check"):
        status, _, err = run_cli(command, path)
        assert status == 2 and "must not depend on velocities" in err and f"{path}:9:" in err, err


def test_check_reports_an_inertia_no_body_has(write_spec, run_cli):
    """Turning about z alone, the body's izz > ixx + iyy never shows in D: check says so."""
    body = """
        name: badi
        coordinates: [q]
        parameters: {m: 1.0}
        bodies:
          b:
            parent: world
            joint: {type: revolute, coordinate: q, axis: [0, 0, 1]}
            mass: m
            com: [1, 0, 0]
            inertia: INERTIA
    """
    for inertia, problem in (("[0.1, 0.1, 0.5]", "is larger than the sum of the other two"),
                             ("[-0.1, 0.3, 0.3]", "a principal moment is negative"),
                             ("[0.3, 0.3, 0.3, 0.29, 0, 0.29]", "a principal moment is negative")):
        status, out, err = run_cli("check", write_spec(body.replace("INERTIA", inertia)))
        assert status == 1 and "FAIL  inertias physical" in out and problem in out and "'b'" in out, (inertia, out)
    status, out, _ = run_cli("check", write_spec(body.replace("INERTIA", "[0.1, 0.2, 0.3]")))
    assert status == 0 and "ok    inertias physical" in out


def test_a_urdfs_inertia_is_checked_too(tmp_path, run_cli):
    path = tmp_path / "robot.urdf"
    path.write_text(robot().replace('izz="0.2"', 'izz="0.5"'))
    status, out, _ = run_cli("check", path)
    assert status == 1 and "'arm': the principal moment 0.5 is larger" in out


# -- 3. URDF read as written by default ---------------------------------------------------------

def test_urdf_angles_are_read_as_written_and_the_option_says_what_it_changed(tmp_path, run_cli):
    path = tmp_path / "robot.urdf"
    path.write_text(robot(rpy="1.5708 0 0", xyz="0 0 0.1"))
    status, written, err = run_cli("derive", path, "-f", "python")
    assert status == 0 and "note: " in err and "holds 1 rpy angle within 3.7e-06 rad of a right angle (1.5708)" in err
    status, right, err = run_cli("derive", path, "-f", "python", "--right-angles")
    assert status == 0 and "--right-angles read 1 rpy angle" in err and "at most 3.7e-06 rad" in err
    assert written != right
    status, _, again = run_cli("derive", path, "-f", "python", "--right-angles")  # the cache says it too
    assert status == 0 and again == err
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\nright_angles: true\n")
    status, from_key, err = run_cli("derive", description, "-f", "python")
    assert status == 0 and "--right-angles read" in err
    description.write_text("urdf: robot.urdf\nright_angles: maybe\n")
    status, _, err = run_cli("derive", description)
    assert status == 2 and "right_angles must be true or false" in err and f"{description}:2:" in err


def test_exact_angles_is_still_accepted():
    assert lagrangegen("derive", SPECS / "spring_mass.yaml", "--exact-angles").returncode == 0


# -- 4. no file but the outputs is written, as derive writes them --------------------------------

def test_derive_never_overwrites_the_urdf_its_description_reads(tmp_path, run_cli):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(robot())
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\n")
    status, _, err = run_cli("derive", description, "--output", urdf)
    assert status == 2 and "it is a file this run reads" in err
    assert urdf.read_text() == robot()


def test_simulate_never_overwrites_its_description(tmp_path, run_cli):
    description = tmp_path / "system.pdf"
    text = (SPECS / "spring_mass.yaml").read_text()
    description.write_text(text)
    status, _, err = run_cli("simulate", description, "--duration", "0.1", "--plot", description)
    assert status == 2 and "it is a file this run reads" in err
    assert description.read_text() == text


def test_plots_are_written_as_derive_writes_files(tmp_path, run_cli):
    spec = SPECS / "spring_mass.yaml"
    target = tmp_path / "real.png"
    target.write_text("old")
    link = tmp_path / "run.png"
    link.symlink_to(target)
    status, _, err = run_cli("simulate", spec, "--duration", "0.1", "--plot", link, "-o", tmp_path / "run.csv")
    assert status == 0, err
    assert link.is_symlink() and target.read_bytes().startswith(b"\x89PNG")
    fifo = tmp_path / "pipe.svg"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        status, _, err = run_cli("simulate", spec, "--duration", "0.1", "--plot", fifo, "-o", tmp_path / "run.csv")
        assert status == 0, err
        assert b"<svg" in os.read(reader, 1 << 20)
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    status, _, err = run_cli("simulate", spec, "--duration", "0.1", "--plot", tmp_path / "new" / "run.png")
    assert status == 0 and (tmp_path / "new" / "run.png").exists(), err  # a folder made, as derive makes one


def test_a_failed_simulation_leaves_nothing_behind(tmp_path, run_cli):
    spec = SPECS / "double_pendulum.yaml"
    status, _, err = run_cli("simulate", spec, "--initial", "theta1'=1e300", "--plot", tmp_path / "run.png",
                             "--animate", tmp_path / "run.gif", "-o", tmp_path / "run.csv")
    assert status == 2 and "not finite" in err
    assert list(tmp_path.iterdir()) == []


def test_a_plot_into_a_file_that_is_no_folder_names_the_path(tmp_path, run_cli):
    (tmp_path / "file").write_text("x")
    status, _, err = run_cli("simulate", SPECS / "spring_mass.yaml", "--duration", "0.1",
                             "--plot", tmp_path / "file" / "run.png")
    assert status == 2 and str(tmp_path / "file") in err, err


# -- 5. simulate and linearize: never exit 3, never a silent hang -------------------------------

@pytest.mark.parametrize("arguments, message", [
    (["--initial", "theta1'=1e300"],
     "the simulation stopped: theta1'', theta2'' are not finite at t = 0 (the state (0, 0, 1e+300, 0))"),
    (["--param", "m1=1e308", "--initial", "theta1=1"], "the simulation stopped"),
    (["--param", "l1=1e-300", "--param", "m1=1e-300", "--initial", "theta1=1"], "the simulation stopped"),
])
def test_numerical_failures_say_what_and_when(arguments, message):
    result = lagrangegen("simulate", SPECS / "double_pendulum.yaml", "--duration", "1", *arguments, timeout=120)
    assert result.returncode == 2 and message in result.stderr and "internal error" not in result.stderr, result.stderr
    assert "Warning" not in result.stderr


def test_an_input_that_overflows_is_located_in_time(write_spec):
    path = write_spec(PENDULUM.replace("gravity:", "inputs: {tau: theta}\n    gravity:"))
    result = lagrangegen("simulate", path, "--duration", "2", "--input", "tau=1e-300*exp(1000*t - 500)")
    assert result.returncode == 2 and "--input tau cannot be computed at t = 1.2" in result.stderr, result.stderr
    assert "Warning" not in result.stderr


def test_a_stiff_system_is_integrated_by_an_implicit_method(write_spec):
    """A damper of 1e7 kept DOP853 busy for minutes without a word; Radau takes a second."""
    path = write_spec("""
        name: stiff
        coordinates: [x]
        parameters: {m: 1.0, k: 10.0, b: 1.0e7}
        bodies:
          mass: {mass: m, com: [x, 0]}
        springs:
          - {stiffness: k, on: x}
        dampers:
          - {coefficient: b, on: x}
    """)
    began = time.monotonic()
    result = lagrangegen("simulate", path, "--duration", "10", "--initial", "x=1", timeout=120)
    assert result.returncode == 0, result.stderr
    assert "the system is stiff" in result.stderr and "integrating with Radau" in result.stderr
    assert time.monotonic() - began < 60
    rows = result.stdout.splitlines()
    x_end = float(rows[-1].split(",")[1])
    assert abs(x_end - np.exp(-10 * 10 / 1e7)) < 1e-6  # x' = -k x / b: the slow mode


def test_a_run_past_its_time_limit_stops_with_a_message(write_spec):
    result = lagrangegen("simulate", SPECS / "double_pendulum.yaml", "--duration", "9000", "--samples", "10",
                         "--initial", "theta1=2", "--time-limit", "2", timeout=120)
    assert result.returncode == 2 and "--time-limit" in result.stderr, result.stderr


def test_a_coordinate_named_t_is_refused(write_spec, run_cli):
    status, _, err = run_cli("derive", write_spec("name: tt\ncoordinates: [t]\nbodies:\n  b: {mass: 1, com: [t, 0]}\n"))
    assert status == 2 and "'t' is time" in err and ":2:" in err, err


def test_linearize_off_an_equilibrium_says_so_with_the_drift(run_cli):
    status, out, err = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=0.3")
    assert status == 0, err
    assert "not an equilibrium" in out and "dx/dt = f0 + A (x - x0) + B (u - u0)" in out and "f0_4 = " in out
    status, out, _ = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=0")
    assert "not an equilibrium" not in out and "dx/dt = A x + B u" in out
    status, out, _ = run_cli("linearize", SPECS / "cart_pole.yaml", "--at", "theta=0.3", "-f", "latex")
    assert "not an equilibrium" in out and "f_{0,4}" in out


def test_linearize_where_d_is_singular_says_why(write_spec, run_cli):
    path = write_spec("""
        name: sing
        coordinates: [r, phi]
        parameters: {m: 1.0}
        bodies:
          p: {mass: m, com: [r*cos(phi), r*sin(phi)]}
    """)
    status, _, err = run_cli("linearize", path, "--at", "r=0")
    assert status == 2 and "D is singular at the point (r = 0, phi = 0)" in err, err
    status, _, err = run_cli("linearize", path, "--at", "r=1, r=2")
    assert status == 2 and "'r' is given twice" in err


# -- 6. the generated Python's single state, as its batch and the C ------------------------------

def test_one_state_gives_what_a_batch_gives_at_extreme_states(write_spec, tmp_path):
    path = write_spec("""
        name: extreme
        coordinates: [x, y]
        parameters: {m: 1.0}
        inputs: {f: x}
        bodies:
          b: {mass: m, com: [x, y]}
        potential: [exp(x) + sqrt(y) + 1/x + y**5]
    """)
    module = import_python(derive_for_code(load_spec(path)), tmp_path)
    for state in ([1000.0, 1.0], [1.0, -1.0], [0.0, 1.0], [1e300, 1e300], [np.inf, np.nan]):
        with np.errstate(all="ignore"):
            one = module.G(state)
            batch = module.G(np.array([state]))[0]
            qdd = module.forward_dynamics(state, [0.0, 0.0], [1.0])
        assert np.array_equal(one, batch, equal_nan=True), (state, one, batch)
        assert qdd.shape == (2,)


# -- messages that say what to do ----------------------------------------------------------------

def test_urdf_friction_is_told_the_key_a_robot_description_takes(tmp_path, run_cli):
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(robot(extra='<dynamics damping="0.1" friction="0.2"/>'))
    status, _, err = run_cli("simulate", urdf, "--duration", "0.1")
    assert status == 2 and "joint 'j1'" in err and "coulomb_smoothing: {j1: 0.01}" in err
    assert f"a description that reads it (urdf: {urdf})" in err and err.startswith(f"{urdf}:1:"), err
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\n")
    status, _, err = run_cli("simulate", description, "--duration", "0.1")
    assert status == 2 and "coulomb_smoothing: {j1: 0.01}" in err and "in the description" in err
    description.write_text("urdf: robot.urdf\ncoulomb_smoothing: {j1: 0.01}\n")
    status, out, err = run_cli("simulate", description, "--duration", "0.1")
    assert status == 0 and out.startswith("t,"), err
    description.write_text("urdf: robot.urdf\ncoulomb: {j1: 0}\ncoulomb_smoothing: {j1: 0.01}\n")
    assert run_cli("simulate", description, "--duration", "0.1")[0] == 0
    (tmp_path / "plain.urdf").write_text(robot())
    description.write_text("urdf: plain.urdf\ncoulomb_smoothing: {j1: 0.01}\n")
    status, _, err = run_cli("derive", description)
    assert status == 2 and "has no Coulomb friction" in err and f"{description}:2:" in err


def test_a_urdf_that_is_a_fifo_says_so(tmp_path, run_cli):
    os.mkfifo(tmp_path / "robot.urdf")
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\n")
    status, _, err = run_cli("derive", description)
    assert status == 2 and "is a FIFO, not a regular file" in err and f"{description}:1:7" in err, err


def test_a_link_listed_twice_as_symbolic_says_so(tmp_path, run_cli):
    (tmp_path / "robot.urdf").write_text(robot())
    description = tmp_path / "spec.yaml"
    description.write_text("urdf: robot.urdf\nsymbolic: [arm, arm]\n")
    status, _, err = run_cli("derive", description)
    assert status == 2 and "symbolic: 'arm' is listed twice (first at line 2)" in err and f"{description}:2:" in err


def test_a_kinetic_term_too_large_to_expand_is_located(write_spec, run_cli):
    """Round 2 left it an error without a place, and one that sent the user to --format c, which
    failed the same way."""
    path = write_spec('name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n  b: {mass: m, com: [x, y]}\n'
                      'kinetic: ["(sin(x)+cos(y)+x+y+1)**64*dot(x)**2"]\n')
    for args in ((), ("-f", "c", "-o", f"{path.parent}/c/")):
        status, _, err = run_cli("derive", path, *args)
        assert status == 2 and f"{path}:6:12: this kinetic energy term expands to more than 50,000 terms" in err, err


def test_a_sign_hidden_in_an_expression_is_refused_as_sign_is(tmp_path, run_cli):
    """atan2(x, x) is a sign(x) to SymEngine (pi/4 or -3 pi/4): in a potential, a position or a
    mass it has no derivative, and is refused, located, as sign(x) and abs(x) are (it was an
    internal error in derive --format c: Derivative(sign(x), x), which nothing evaluates)."""
    for where, text in [("potential", 'potential: ["atan2(x, x) + m*y"]\n'), ("com", "")]:
        path = tmp_path / f"{where}.yaml"
        com = '["atan2(x, x)", y]' if where == "com" else "[x, y]"
        path.write_text("name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n"
                        f"  b: {{mass: m, com: {com}}}\n" + text)
        for command in (("derive",), ("derive", "-f", "c", "-o", str(tmp_path / "out/"))):
            status, _, err = run_cli(*command[:1], path, *command[1:])
            assert status == 2 and "sign(...) of the coordinates cannot be differentiated (the expression" in err
            assert f"{path}:{6 if where == 'potential' else 5}:" in err, err
        assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("line, status, message", [
    ('potential: ["sin(sin((0)**(x)))"]', 2, "its derivative in x is not finite (as of 0**x)"),
    ('potential: ["sin((sin(x))**(x))"]', 0, ""),  # a trigonometric base to a symbolic power: no internal error
    ('constraints:\n  - {name: c, holonomic: ["abs(x)"]}', 2, "constraint 'c': abs(...) of the coordinates"),
    ('constraints:\n  - {name: c, velocity: ["sign(x)*dot(x) + dot(y)"]}', 2, "constraint 'c': sign(...)"),
])
def test_what_the_fuzzers_found_next(line, status, message, tmp_path, run_cli):
    path = tmp_path / "hostile.yaml"
    path.write_text("name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0}\nbodies:\n  b: {mass: m, com: [x, y]}\n"
                    + line + "\n")
    found, _, err = run_cli("derive", path, "-f", "c", "-o", tmp_path / "out/")
    assert found == status and message in err, err
    if status:
        assert f"{path}:6:" in err or f"{path}:7:" in err, err
