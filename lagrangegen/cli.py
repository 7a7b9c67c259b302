"""The `lagrangegen` command: derive and check.

Exit statuses: 0 success, 1 `check` found a property violated, 2 bad input or usage,
3 internal error (a traceback only with --debug).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

from lagrangegen import __version__
from lagrangegen.errors import SpecError
from lagrangegen.progress import no_progress

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None,
                  help="Equations of motion D(q) q'' + C(q, q') q' + G(q) + F(q, q') = B(q) u "
                       "from a YAML description of a mechanical system.")

_debug = False


class Format(str, Enum):
    text = "text"
    latex = "latex"
    python = "python"
    c = "c"


def _render(equations, format: Format, standalone: bool, digits: int = 6, step=no_progress,
            steps: bool = False) -> dict[str, str]:
    """The generated files by name; `--format c` gives two."""
    name = equations.model.name
    if format is Format.text:
        from lagrangegen.emit.text import render_text
        return {f"{name}.txt": render_text(equations, digits, step, steps)}
    if format is Format.latex:
        from lagrangegen.emit.latex import render_latex
        return {f"{name}.tex": render_latex(equations, standalone, digits, step, steps)}
    if format is Format.python:
        from lagrangegen.emit.python import render_python
        return {f"{name}.py": render_python(equations)}
    from lagrangegen.emit.c import render_c
    return render_c(equations)


def _say(text: str) -> None:
    """Write to standard output; a failure (a full disk, a closed or broken pipe) is reported as
    bad usage (exit 2), not as an internal error."""
    stream = sys.stdout
    if stream is None:
        raise SpecError(None, "cannot write the output: standard output is closed")
    try:
        stream.write(text)
        stream.flush()
    except (OSError, ValueError) as exc:
        try:  # Python's own flush at exit would fail again and print a traceback
            os.dup2(os.open(os.devnull, os.O_WRONLY), stream.fileno())
        except (OSError, ValueError):
            pass
        raise SpecError(None, f"cannot write to standard output: {getattr(exc, 'strerror', None) or exc}") from None


@contextmanager
def _interruptible():
    """Ctrl-C ends the process at once while it computes, even inside a long SymEngine call
    (which does not return to Python to see the interrupt). Nothing is being written then: the
    output is written after, under Python's handler, which rolls a half-done write back."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _version(value: bool) -> None:
    if value:
        _say(f"lagrangegen {__version__}\n")
        raise typer.Exit()


@app.callback()
def options(
    debug: bool = typer.Option(False, "--debug", help="Show a traceback on internal errors."),
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
) -> None:
    global _debug
    _debug = debug


EXACT_ANGLES_HELP = ("URDF: take rpy angles literally (by default a right angle written to 4 or more decimals, "
                     "1.5708, is exactly pi/2).")


def _equations(spec_path: Path, step, for_code: bool = False, exact_angles: bool = False):
    """(the description, the equations in the formulation derive.formulation chooses for code or
    for people)."""
    from lagrangegen.derive import derive_for_code, derive_for_people
    from lagrangegen.spec import load_spec

    step("reading the description")
    spec = load_spec(spec_path, exact_angles)
    return spec, (derive_for_code if for_code else derive_for_people)(spec, step)


NO_CACHE_HELP = "Derive anew, neither reading nor writing the cache of earlier results."


@app.command()
def derive(
    spec: Path = typer.Argument(..., help="The system description (YAML)."),
    format: Format = typer.Option(Format.text, "--format", "-f", help="Output format."),
    output: Optional[str] = typer.Option(None, "--output", "-o",
                                          help="A folder for the generated files, or a file path for one-file formats."),
    standalone: bool = typer.Option(False, "--standalone", help="LaTeX: a whole document instead of a fragment."),
    exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP),
    digits: int = typer.Option(6, "--digits", min=1, max=17,
                               help="Text and LaTeX: significant digits of a number shown as a decimal."),
    steps: bool = typer.Option(False, "--steps", help="Text and LaTeX: the derivation step by step, as a lecture "
                                                      "shows it (systems of up to 4 coordinates)."),
    regressor: bool = typer.Option(False, "--regressor", help="Text: the regressor's standard parameters and the "
                                                              "base parameters as combinations of them."),
    no_cache: bool = typer.Option(False, "--no-cache", help=NO_CACHE_HELP),
) -> None:
    """Derive the equations of motion and print or write them."""
    from lagrangegen import cache

    if standalone and format is not Format.latex:
        raise typer.BadParameter("--standalone goes with --format latex", param_hint="--standalone")
    if steps and format not in (Format.text, Format.latex):
        raise typer.BadParameter("--steps goes with --format text or latex", param_hint="--steps")
    if regressor and (format is not Format.text or steps):
        raise typer.BadParameter("--regressor goes with --format text, without --steps", param_hint="--regressor")
    entry = None if no_cache else cache.key(
        ["derive", format.value, f"standalone={standalone}", f"exact-angles={exact_angles}", f"digits={digits}",
         f"steps={steps}", f"regressor={regressor}"], spec)
    found = cache.load(entry)
    if found is not None:
        files = found["files"]
    else:
        from lagrangegen.progress import progress

        with progress() as step, _interruptible():
            read, equations = _equations(spec, step, for_code=format in (Format.python, Format.c) or regressor,
                                          exact_angles=exact_angles)
            step(f"generating {format.value}")
            if regressor:
                from lagrangegen.emit.text import render_regressor_text
                files = {f"{equations.model.name}.txt": render_regressor_text(equations, digits)}
            else:
                files = _render(equations, format, standalone, digits, step, steps)
        cache.store(entry, {"files": files}, read.files)
    if output is None:
        if len(files) > 1:
            raise typer.BadParameter(f"--format {format.value} writes {len(files)} files: give a folder",
                                     param_hint="--output")
        _say("".join(files.values()))
    else:
        from lagrangegen.emit.output import destinations, write_files

        write_files(destinations(output, files), protected=spec)


@app.command()
def check(spec: Path = typer.Argument(..., help="The system description (YAML)."),
          exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP),
          no_cache: bool = typer.Option(False, "--no-cache", help=NO_CACHE_HELP)) -> None:
    """Validate a description and verify the properties of its equations."""
    from lagrangegen import cache

    entry = None if no_cache else cache.key(["check", f"exact-angles={exact_angles}"], spec)
    found = cache.load(entry)
    if found is None:
        reads, report_text, ok = _checked(spec, exact_angles)
        found = {"files": {}, "report": report_text, "ok": ok}
        cache.store(entry, found, reads)
    _say(found["report"])
    if not found["ok"]:
        raise typer.Exit(1)


def _checked(spec: Path, exact_angles: bool) -> tuple[tuple[str, ...], str, bool]:
    """(the description's files, the report of `check`, whether every property holds)."""
    from lagrangegen.check import check as check_equations
    from lagrangegen.progress import progress

    with progress() as step, _interruptible():
        read, equations = _equations(spec, step, exact_angles=exact_angles)
        report = check_equations(equations, step)
    n, m = report.degrees_of_freedom, len(report.inputs)
    if m == 0:
        actuation = "unactuated"
    elif report.actuated_rank < n:
        actuation = f"underactuated (rank B = {report.actuated_rank} < {n})"
    else:
        actuation = "fully actuated"
    lines = [f"{equations.model.name}: {n} degree{'s' * (n != 1)} of freedom ({', '.join(report.coordinates)}), "
             f"{m} input{'s' * (m != 1)}{' (' + ', '.join(report.inputs) + ')' if m else ''}: {actuation}"]
    if report.sampled_parameters:
        lines.append(f"  parameters without default, sampled in [0.5, 2]: {', '.join(report.sampled_parameters)}")
    for finding in report.findings:
        lines.append(f"  {'ok  ' if finding.ok else 'FAIL'}  {finding.name}" + (f": {finding.detail}" if finding.detail else ""))
    return read.files, "".join(line + "\n" for line in lines), report.ok


@app.command()
def simulate(
    spec: Path = typer.Argument(..., help="The system description (YAML) or a URDF robot."),
    duration: float = typer.Option(10.0, "--duration", help="Seconds to simulate."),
    initial: str = typer.Option("", "--initial", help="Initial values, e.g. \"q1=0.3, q2'=0\" (others 0)."),
    inputs: list[str] = typer.Option([], "--input", help="An input as an expression of t, q, dot(q) and the "
                                                          "parameters, e.g. 'u1=0.5*sin(t)' (others 0)."),
    parameters: list[str] = typer.Option([], "--param", help="A parameter's value, e.g. 'm1=2' (else its default)."),
    method: Optional[str] = typer.Option(None, "--method", help="scipy's solve_ivp method [default: DOP853]."),
    rtol: Optional[float] = typer.Option(None, "--rtol", help="Relative tolerance [default: 1e-11]."),
    atol: Optional[float] = typer.Option(None, "--atol", help="Absolute tolerance [default: 1e-12]."),
    samples: Optional[int] = typer.Option(None, "--samples", min=2, help="Rows of output (100 per second by default)."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="The run as CSV (else to standard output)."),
    plot: Optional[str] = typer.Option(None, "--plot", help="A plot of q, q' and the energy: .png, .svg or .pdf."),
    animate: Optional[str] = typer.Option(None, "--animate", help="The motion drawn: .gif or .mp4."),
    exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP),
) -> None:
    """Simulate the motion from the generated Python (scipy's solve_ivp), with a CSV, a plot and an animation."""
    from lagrangegen.simulate import Settings

    given = {"method": method, "rtol": rtol, "atol": atol}  # (the defaults are simulate's, documented in --help)
    settings = Settings(duration, initial, tuple(inputs), tuple(parameters), samples=samples,
                        **{key: value for key, value in given.items() if value is not None})
    for option, value, suffixes in (("--plot", plot, (".png", ".svg", ".pdf")), ("--animate", animate, (".gif", ".mp4"))):
        if value is not None and Path(value).suffix.lower() not in suffixes:
            raise typer.BadParameter(f"a file ending in {', '.join(suffixes)}", param_hint=option)
    try:
        from lagrangegen import plots, simulate as simulation
    except ImportError as error:
        raise SpecError(None, f"simulate needs scipy and matplotlib ({error.name} is missing): "
                              "pip install 'lagrangegen[sim]'") from None
    from lagrangegen.progress import progress

    with progress() as step, _interruptible():
        read, equations = _equations(spec, step, for_code=True, exact_angles=exact_angles)
        simulation.require_continuous_friction(read)
        simulation.prepare(equations, settings)  # every option read before anything runs
        if animate is not None and not any(b.position is not None for b in equations.model.bodies):
            raise typer.BadParameter("the system has no bodies with a place to draw (only kinetic terms)",
                                     param_hint="--animate")
        run = simulation.simulate(equations, settings, step)
        pictures = []
        for value, draw in ((plot, plots.plot), (animate, lambda r, p: plots.animate(r, p, step))):
            if value is not None:
                step(f"writing {value}")
                pictures.append((Path(value), _drawn(draw, run, Path(value))))
    text = plots.csv_text(run)
    if output is None:
        _say(text)
    else:
        from lagrangegen.emit.output import destinations, write_files

        write_files(destinations(output, {f"{equations.model.name}.csv": text}), protected=spec)
    for target, temporary in pictures:
        os.replace(temporary, target)


@app.command()
def linearize(
    spec: Path = typer.Argument(..., help="The system description (YAML)."),
    at: str = typer.Option("", "--at", help="The point, e.g. \"theta=pi, x=0\" (coordinates and rates; others 0)."),
    inputs: str = typer.Option("", "--input", help="The inputs there, e.g. 'force=0' (others 0)."),
    format: Format = typer.Option(Format.text, "--format", "-f", help="text or latex."),
) -> None:
    """A and B of x' = A x + B u about a point, symbolically (systems of up to 4 coordinates)."""
    from lagrangegen.linearize import linearization_latex, linearization_text, linearized
    from lagrangegen.progress import progress

    if format not in (Format.text, Format.latex):
        raise typer.BadParameter("linearize prints text or latex", param_hint="--format")
    with progress() as step, _interruptible():
        _, equations = _equations(spec, step)
        A, B, point = linearized(equations, at, inputs)
    _say((linearization_text if format is Format.text else linearization_latex)(equations, A, B, point))


def _drawn(draw, run, target: Path) -> Path:
    """The picture drawn into a temporary file beside the target (renamed over it once all is
    done: an error leaves no file behind)."""
    import tempfile

    handle, name = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".", prefix=".lagrangegen-",
                                    suffix=target.suffix)
    os.close(handle)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)  # as any file the user makes (mkstemp's are private)
    try:
        draw(run, Path(name))
    except BaseException:
        os.unlink(name)
        raise
    return Path(name)


def main() -> None:
    try:
        app()
    except SpecError as error:
        typer.echo(f"error: {error}" if error.where is None else str(error), err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        sys.exit(130)
    except OSError as error:  # writing --help to a full disk or a closed pipe: not an internal error
        try:
            typer.echo(f"error: cannot write: {error.strerror or error}", err=True)
        except OSError:
            pass
        sys.exit(2)
    except Exception:  # an internal error: short, unless --debug
        if _debug or "--debug" in sys.argv:
            raise
        typer.echo("lagrangegen: internal error. Please report it with the description file; "
                   "run with --debug for the traceback.", err=True)
        sys.exit(3)
