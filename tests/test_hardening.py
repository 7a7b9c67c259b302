"""Hostile and unusual descriptions and invocations (issue 11, classes 4 and 6 to 9): values that
are not real, limits walked around, internal errors that are the user's, slow cliffs on small
inputs, and the smaller ones. Each ends in a located error (exit 2), a `check` failure (exit 1)
or a result, quickly; never exit 3, a hang or a traceback."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import SPECS, require_tool
from generated import import_python
from lagrangegen.derivation import derive_for_code
from lagrangegen.spec import load_spec

HEAD = "name: hostile\ncoordinates: [x]\nparameters: {m: 1.0, k: 2.0}\n"
BODY = "bodies:\n  b: {mass: m, com: [x, 0]}\n"


def lagrangegen(*args, timeout=60, **options) -> subprocess.CompletedProcess:
    """The command in a new process (for what must not hang, and for real file descriptors)."""
    return subprocess.run([sys.executable, "-m", "lagrangegen", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **options)


# -- class 4: values that are not real -------------------------------------------------------

@pytest.mark.parametrize("text, line, column, message", [
    (HEAD + "bodies:\n  b: {mass: acos(2), com: [x, 0]}\n", 5, 13, "acos(2) is not a real number"),
    (HEAD + BODY + "potential: [sqrt(-1)*x]\n", 6, 13, "sqrt(-1) is not a real number"),
    (HEAD + "bodies:\n  b: {mass: m, com: [x + log(-1), 0]}\n", 5, 26, "log(-1) is not a real number"),
    (HEAD + "bodies:\n  b: {mass: m, com: [x*exp(sqrt(-4)), 0]}\n", 5, 28, "not a real number"),
    (HEAD + BODY + "potential: [(-1)**x]\n", 6, 13, "a negative number to a power that is not an integer"),
    (HEAD.replace("m: 1.0", "m: -1.0") + "bodies:\n  b: {mass: sqrt(m), com: [x, 0]}\n", 5, 13,
     "not a real number at the default parameters"),
    (HEAD.replace("m: 1.0", "m: 0.0") + "bodies:\n  b: {mass: 1/m, com: [x, 0]}\n", 5, 13, "not finite"),
])
def test_values_that_are_not_real_are_located(text, line, column, message, write_spec, run_cli):
    path = write_spec(text)
    for command in ("derive", "check"):
        status, _, err = run_cli(command, path)
        assert status == 2 and f"{path}:{line}:{column}: " in err and message in err, err


def test_values_not_real_at_some_states_fail_check(write_spec, run_cli):
    path = write_spec(HEAD + "bodies:\n  b: {mass: sqrt(x - 5), com: [x, 0]}\n")
    status, out, err = run_cli("check", path)
    assert status == 1, err
    assert re.search(r"FAIL  masses, inertias and positions real and finite .*mass \(.*:5:13\) is nan", out), out
    status, _, _ = run_cli("derive", path)  # a domain, like sqrt(x): the equations are still derived
    assert status == 0


def test_batched_forward_dynamics_refuses_a_nan_inertia(write_spec, tmp_path):
    path = write_spec(HEAD + "inputs: {f: x}\nbodies:\n  b: {mass: m*sqrt(x), com: [x, 0]}\n")
    module = import_python(derive_for_code(load_spec(path)), tmp_path)
    with pytest.raises(ValueError):  # one state: Python's math already refuses sqrt(-1)
        module.forward_dynamics([-1.0], [0.0], [1.0])
    with pytest.raises(ValueError, match="not positive definite"), np.errstate(invalid="ignore"):
        module.forward_dynamics(np.array([[1.0], [-1.0]]), np.zeros((2, 1)), np.ones((2, 1)))


# -- class 6: limits that could be walked around ----------------------------------------------

@pytest.mark.parametrize("text, message", [
    (HEAD + BODY + "potential: [((x**64)**64)**64]\n", "the power 4096"),
    (HEAD + BODY + "definitions:\n  a: x**64\n  b2: a**64\npotential: [b2]\n", "the power 4096"),
    (HEAD + BODY + "potential: [(x**64)*(x**64)]\n", "the power 128"),
])
def test_powers_are_bounded_as_they_combine(text, message, write_spec, run_cli):
    status, _, err = run_cli("derive", write_spec(text))
    assert status == 2 and message in err and re.search(r":\d+:\d+: ", err), err


@pytest.mark.parametrize("uses", [1000, 60_000])
def test_an_alias_used_many_times_is_read_once(uses, tmp_path):
    expression = "+".join(f"x**{k}" for k in range(1, 60))
    terms = "".join("  - *e\n" for _ in range(uses))
    path = tmp_path / "aliases.yaml"
    path.write_text(f"name: aliases\ncoordinates: [x]\n{BODY.replace('m,', '1,')}definitions:\n  d: &e \"{expression}\"\n"
                    f"potential:\n{terms}")
    result = lagrangegen("derive", path, timeout=60)
    if uses > 1024:
        assert result.returncode == 2 and "the limit is 1024" in result.stderr, result.stderr
    else:
        assert result.returncode == 0 and "1000" in result.stdout, result.stderr  # one term, counted


@pytest.mark.parametrize("source", ["/dev/zero", "endless pipe"])
def test_streams_are_read_up_to_the_limit(source):
    if source == "/dev/zero":
        result = lagrangegen("derive", "/dev/zero")
    else:
        producer = subprocess.Popen(["yes", "a: b"], stdout=subprocess.PIPE)
        try:
            result = lagrangegen("derive", "/dev/stdin", stdin=producer.stdout)
        finally:
            producer.kill()
            producer.wait()
    assert result.returncode == 2 and "the limit is 1048576" in result.stderr, result.stderr


def test_a_fifo_nobody_writes_to_is_given_up_on(tmp_path, run_cli, monkeypatch):
    from lagrangegen.spec import source
    monkeypatch.setattr(source, "STREAM_IDLE_SECONDS", 0.3)
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    status, _, err = run_cli("derive", fifo)
    assert status == 2 and "nothing to read" in err, err


def test_a_description_from_a_pipe(tmp_path):
    text = (SPECS / "spring_mass.yaml").read_bytes()
    result = lagrangegen("derive", "/dev/stdin", input=text.decode())
    assert result.returncode == 0 and "spring_mass" in result.stdout, result.stderr


# -- class 7: the user's errors, not internal ones ---------------------------------------------

@pytest.mark.parametrize("text, message", [
    (HEAD + "gears:\n  - {driver: x, driven: y, ratio: 0}\nbodies:\n  b: {mass: m, com: [y, 0]}\n",
     "the gear ratio is 0"),
    (HEAD + "gears:\n  - {driver: x, driven: y, ratio: k - k}\nbodies:\n  b: {mass: m, com: [y, 0]}\n",
     "the gear ratio is 0"),
    (HEAD + "gears:\n  - {driver: x, driven: y, ratio: sin(k)**2 + cos(k)**2 - 1}\nbodies:\n  b: {mass: m, com: [y, 0]}\n",
     "the gear ratio is 0"),
    (HEAD.replace("k: 2.0", "k: 0") + "gears:\n  - {driver: x, driven: y, ratio: k}\nbodies:\n  b: {mass: m, com: [y, 0]}\n",
     "0 at the default parameters"),
    ("name: c\nparameters: {g: 9.81}\nchain:\n  convention: dh\n  links:\n    - {joint: revolute, coordinate: q1, "
     "mass: 1, coulomb: 0.1, coulomb_smoothing: 0}\n", "coulomb_smoothing is 0"),
    (HEAD + 'description: "bad \\ud800 text"\n' + BODY, "lone surrogate"),
])
def test_user_errors_are_located_not_internal(text, message, write_spec, run_cli):
    status, _, err = run_cli("derive", write_spec(text))
    assert status == 2 and message in err and re.search(r":\d+:\d+: ", err), err


def test_write_errors_on_standard_output():
    spec = SPECS / "spring_mass.yaml"
    with open("/dev/full", "w") as full:
        for args in (("derive", spec), ("check", spec), ("--help",), ("--version",)):
            result = subprocess.run([sys.executable, "-m", "lagrangegen", *map(str, args)], stdout=full,
                                    stderr=subprocess.PIPE, text=True, timeout=60)
            assert result.returncode == 2 and "No space left" in result.stderr, (args, result.stderr)
    closed = subprocess.run([sys.executable, "-m", "lagrangegen", "derive", str(spec)], stdout=None,
                            stderr=subprocess.PIPE, text=True, timeout=60, preexec_fn=lambda: os.close(1))
    assert closed.returncode == 2 and "standard output is closed" in closed.stderr, closed.stderr


# -- class 8: small inputs, bounded work ---------------------------------------------------------

def _slow_cliffs() -> dict[str, str]:
    parameters = ", ".join(f"a{i}: 0.1" for i in range(18))
    rotations = ", ".join(f"[{'xyz'[i % 3]}, q{i % 3 + 1}]" for i in range(60))
    inputs = "".join(f"  u{i}: {'x' if i % 2 else 'y'}\n" for i in range(20_000))
    return {
        "sin of a sum of 18 parameters": f"name: s\ncoordinates: [x]\nparameters: {{{parameters}}}\n"
                                         f"bodies:\n  b: {{mass: 1, com: [x, 0]}}\n"
                                         f"potential: [\"sin({'+'.join(f'a{i}' for i in range(18))})*x\"]\n",
        "60 elementary rotations": f"name: r\ncoordinates: [q1, q2, q3]\nbodies:\n  b: {{mass: 1, com: [0, 0, 0], "
                                   f"rotation: [{rotations}], inertia: [1, 2, 3]}}\n",
        "20,000 inputs": f"name: i\ncoordinates: [x, y]\ninputs:\n{inputs}bodies:\n  b: {{mass: 1, com: [x, y]}}\n",
        "kinetic term (a+b+c+d+e)**64": "name: k\ncoordinates: [x]\nparameters: {a: 1, b: 1, c: 1, d: 1, e: 1}\n"
                                        "bodies:\n  body: {mass: 1, com: [x, 0]}\nkinetic: [\"(a+b+c+d+e)**64\"]\n",
        "kinetic term (a+b+c+d+e)**64 dot(x)**2": "name: k\ncoordinates: [x]\nparameters: {a: 1, b: 1, c: 1, d: 1, e: 1}\n"
                                                  "bodies:\n  body: {mass: 1, com: [x, 0]}\n"
                                                  "kinetic: [\"(a+b+c+d+e)**64*dot(x)**2\"]\n",
    }


@pytest.mark.parametrize("case", sorted(_slow_cliffs()))
def test_small_inputs_end_quickly(case, tmp_path):
    """Each took a minute or more; now each ends in seconds, with equations or a located error.
    (The timeout is generous for slow machines: it is not a speed test.)"""
    path = tmp_path / "cliff.yaml"
    path.write_text(_slow_cliffs()[case])
    for args in (("derive", path), ("derive", path, "--format", "c", "--output", f"{tmp_path}/out/")):
        result = lagrangegen(*args, timeout=45)
        assert result.returncode in (0, 2), result.stderr
        if result.returncode == 2:
            assert "internal error" not in result.stderr and "Traceback" not in result.stderr


# -- class 9: the smaller ones -------------------------------------------------------------------

def test_a_hash_in_a_quoted_expression_is_an_error(write_spec, run_cli):
    path = write_spec(HEAD + BODY + 'potential: ["k*x**2 # + x**3"]\n')
    status, _, err = run_cli("derive", path)
    assert status == 2 and f"{path}:6:21: '#'" in err, err


def test_control_characters_never_reach_the_terminal(write_spec, run_cli):
    path = write_spec(HEAD + 'description: "red \\e[31m bell \\a done"\n' + BODY)
    status, out, _ = run_cli("derive", path)
    assert status == 0 and "\x1b" not in out and "\x07" not in out and "red" in out


def test_names_with_package_modifiers_compile_with_amsmath_alone(write_spec, run_cli, tmp_path):
    require_tool("pdflatex")
    path = write_spec("name: fancy\ncoordinates: [xscr, Mfrak]\nparameters: {mscr: 1.0, Ifrak: 2.0, a_bscr: 1.0}\n"
                      "bodies:\n  b: {mass: mscr + a_bscr, com: [xscr, Mfrak], angle: Mfrak, inertia: Ifrak}\n")
    tex = tmp_path / "fancy.tex"
    status, _, err = run_cli("derive", path, "--format", "latex", "--standalone", "--output", tex)
    assert status == 0, err
    assert r"\mathscr" not in tex.read_text() and r"\mathfrak" not in tex.read_text()
    result = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", tex.name], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout[-2000:]


def test_ctrl_c_acts_at_once_inside_a_long_derivation(tmp_path):
    """A 30-joint chain's text takes 15 s, much of it inside SymEngine, which never returns to
    Python to notice an interrupt: Ctrl-C must end the process within a second or two anyway."""
    from lagrangegen.examples import random_chain_description

    path = tmp_path / "chain30.yaml"
    path.write_text(random_chain_description(30, "dh", links=30))
    process = subprocess.Popen([sys.executable, "-m", "lagrangegen", "derive", str(path), "--no-cache"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    time.sleep(4)
    assert process.poll() is None, "the derivation ended before it could be interrupted"
    process.send_signal(signal.SIGINT)
    started = time.monotonic()
    try:
        process.wait(timeout=10)
    finally:
        process.kill()
    assert time.monotonic() - started < 3, "Ctrl-C took more than 3 s to act"
    assert process.returncode in (-signal.SIGINT, 130)


def test_numbers_of_thousands_of_digits_in_every_output(write_spec, run_cli, tmp_path):
    """Found by the hostile-expression fuzzer: (1e-308 - atan2(-64, 0.5))**-64 expands to exact
    fractions of 20,000 digits, past what Python converts to text: the text shows them as
    decimals, the code as doubles, check as floats; no output fails."""
    path = write_spec("name: hostile\ncoordinates: [x, y]\nparameters: {m: 1.0}\n"
                      "bodies:\n  b: {mass: m, com: [x, y]}\n"
                      'kinetic: ["(((abs(1e-308))-(atan2(-64, 0.5)))**(-64))*dot(x)**2"]\n')
    for command in (["derive", path], ["derive", path, "-f", "latex"], ["derive", path, "-f", "c", "-o", f"{tmp_path}/c/"],
                    ["derive", path, "-f", "python", "-o", f"{tmp_path}/p.py"], ["check", path]):
        status, out, err = run_cli(*command)
        assert status == 0, (command, err)
