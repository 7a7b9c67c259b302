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


class PeopleFormat(str, Enum):
    """What `linearize` prints: for people only (its A and B are symbolic)."""
    text = "text"
    latex = "latex"


class Format(str, Enum):
    text = "text"
    latex = "latex"
    python = "python"
    c = "c"
    cpp = "cpp"
    octave = "octave"
    casadi = "casadi"


class Compact(str, Enum):  # which C functions are loops over the links (emit/compact.py)
    auto = "auto"
    always = "always"
    never = "never"


def _render(equations, format: Format, standalone: bool, digits: int = 6, step=no_progress,
            steps: bool = False, short: bool = False, compact: str = "auto") -> dict[str, str]:
    """The generated files by name; `--format c` gives two."""
    name = equations.model.name
    if format is Format.text:
        from lagrangegen.emit.text import render_text
        return {f"{name}.txt": render_text(equations, digits, step, steps, short)}
    if format is Format.latex:
        from lagrangegen.emit.latex import render_latex
        return {f"{name}.tex": render_latex(equations, standalone, digits, step, steps, short)}
    if format is Format.python:
        from lagrangegen.emit.python import render_python
        return {f"{name}.py": render_python(equations)}
    if format is Format.cpp:
        from lagrangegen.emit.cpp import render_cpp
        return render_cpp(equations)
    if format is Format.octave:
        from lagrangegen.emit.octave import render_octave
        return render_octave(equations)
    if format is Format.casadi:
        from lagrangegen.emit.casadi import render_casadi
        return render_casadi(equations)
    from lagrangegen.emit.c import render_c
    return render_c(equations, compact)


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


RIGHT_ANGLES_HELP = ("URDF: read rpy angles written as rounded right angles (1.5708) as exact multiples of pi/2 "
                     "(smaller code, equations that differ from the file's by that rounding; said on standard "
                     "error). By default a URDF is read as written.")
# --exact-angles was the way to read a URDF as written; that is the default now: kept, hidden, so
# that scripts that pass it go on working.
EXACT_ANGLES_HELP = "URDF: read the angles as written (the default)."


def _say_notes(notes) -> list[str]:
    """Say on standard error what the reading did that the user should know (a spec's notes, or
    those a cached result kept); returns them, for the cache to say again."""
    for note in notes:
        typer.echo(f"note: {note}", err=True)
    return list(notes)


def _read_description(spec_path: Path) -> bytes:
    """The description's bytes, read once: the bytes the cache key hashes are the bytes parsed."""
    from lagrangegen.spec.source import read_bounded

    return read_bounded(spec_path, str(spec_path))


def _equations(spec_path: Path, step, for_code: bool = False, right_angles: bool = False, data: bytes | None = None,
               floating_base: bool = False, selecting: bool = False, functions: tuple | None = None):
    """(the description, the equations in the formulation derivation.formulation chooses for code or
    for people). `selecting`: generated code, of the functions named by `functions` (from
    --functions), else by the description's `functions:`, else all."""
    from lagrangegen.derivation import derive_for_code, derive_for_people
    from lagrangegen.spec import load_spec

    step("reading the description")
    spec = load_spec(spec_path, right_angles, data, floating_base)
    if selecting:
        return spec, derive_for_code(spec, step, functions if functions is not None else spec.functions)
    return spec, (derive_for_code if for_code else derive_for_people)(spec, step)


def _functions_option(text: str | None) -> tuple | None:
    """--functions D,C,G: the names (spec.schema.Name, not located: the message names the option)."""
    from lagrangegen.spec.schema import Name

    if text is None:
        return None
    names = [part.strip() for part in text.split(",")]
    if not all(names):
        raise typer.BadParameter("give function names separated by commas, e.g. D,C,G,forward_dynamics",
                                 param_hint="--functions")
    return tuple(Name(name, None) for name in names)


def _require_no_free_flyer(spec, what: str) -> None:
    """A command not built yet for a free-flyer (contract section 7): refused where its joint is."""
    from lagrangegen.spec.schema import free_flyer_body

    body = free_flyer_body(spec)
    if body is not None:
        raise SpecError(body.joint.where, f"{what} of a system with a free-flyer (body {body.name.text!r} on a floating "
                                          "joint with a quaternion) is not built yet: derive --format python or c "
                                          "gives its equations, integrate and state_derivative; orientation: zyx "
                                          "(roll-pitch-yaw coordinates) takes every command")


def _require_no_constraints(spec, what: str) -> None:
    """An output not built for constrained systems (contract section 7) would leave the
    multipliers out: it is refused where the constraints are."""
    if spec.constraints:
        raise SpecError(spec.constraints[0].where, f"{what} of a system with constraints is not built yet (its "
                                                   "identification needs the multipliers, or the reduced equations' "
                                                   "projection): every --format shows its equations with them")


def _inputs_of(spec_path: Path, read) -> list:
    """The files a run read (no output may be one of them)."""
    return [spec_path, *(r.path for r in read.files)]


FLOATING_BASE_HELP = ("A URDF robot: its root link on a free-flyer (position and unit quaternion, Pinocchio's "
                      "JointModelFreeFlyer) instead of fixed to the world.")
NO_CACHE_HELP = "Derive anew, neither reading nor writing the cache of earlier results."
SUFFIXES = {"text": (".txt",), "latex": (".tex",), "python": (".py",), "c": (".h", ".c"), "cpp": (".hpp",),
            "octave": (".m",), "casadi": (".py",)}  # the files each writes (octave: a folder of them)


@app.command()
def derive(
    spec: Path = typer.Argument(..., help="The system description (YAML)."),
    format: Format = typer.Option(Format.text, "--format", "-f", help="Output format."),
    output: Optional[str] = typer.Option(None, "--output", "-o",
                                          help="A folder for the generated files, or a file path for one-file formats."),
    standalone: bool = typer.Option(False, "--standalone", help="LaTeX: a whole document instead of a fragment."),
    right_angles: bool = typer.Option(False, "--right-angles", help=RIGHT_ANGLES_HELP),
    exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP, hidden=True),
    digits: int = typer.Option(6, "--digits", min=1, max=17,
                               help="Text and LaTeX: significant digits of a number shown as a decimal."),
    steps: bool = typer.Option(False, "--steps", help="Text and LaTeX: the derivation step by step, as a lecture "
                                                      "shows it (systems of up to 4 coordinates)."),
    regressor: bool = typer.Option(False, "--regressor", help="Text: the regressor's standard parameters and the "
                                                              "base parameters as combinations of them."),
    floating_base: bool = typer.Option(False, "--floating-base", help=FLOATING_BASE_HELP),
    short: bool = typer.Option(False, "--short-names", help="Text and LaTeX: the coordinates and inputs as q1, ..., "
                                                            "u1, ... (a URDF's joint names are long), with a legend."),
    functions: Optional[str] = typer.Option(
        None, "--functions", help="Code formats: only these generated functions (and those they are computed "
                                  "from), by name, separated by commas, e.g. D,C,G,forward_dynamics; default all, "
                                  "or the description's functions:."),
    compact: Compact = typer.Option(Compact.auto, "--compact",
                                    help="C: D, C, G, DCG, inverse and forward dynamics as loops over a table of the "
                                         "links: small code that compiles in a second, faster than straight-line code "
                                         "where other work evicts the caches between calls. auto: where the cost "
                                         "model finds the loops faster; always: wherever the system is a tree of "
                                         "joints; never."),
    no_cache: bool = typer.Option(False, "--no-cache", help=NO_CACHE_HELP),
) -> None:
    """Derive the equations of motion and print or write them."""
    from lagrangegen import cache

    if standalone and format is not Format.latex:
        raise typer.BadParameter("--standalone goes with --format latex", param_hint="--standalone")
    if steps and format not in (Format.text, Format.latex):
        raise typer.BadParameter("--steps goes with --format text or latex", param_hint="--steps")
    if short and format not in (Format.text, Format.latex):
        raise typer.BadParameter("--short-names goes with --format text or latex", param_hint="--short-names")
    if regressor and (format is not Format.text or steps):
        raise typer.BadParameter("--regressor goes with --format text, without --steps", param_hint="--regressor")
    code = format not in (Format.text, Format.latex)
    if functions is not None and not code:
        raise typer.BadParameter("--functions goes with a code format (python, c, cpp, octave, casadi)",
                                 param_hint="--functions")
    if compact is not Compact.auto and format is not Format.c:
        raise typer.BadParameter("--compact goes with --format c", param_hint="--compact")
    asked = _functions_option(functions)
    data = _read_description(spec)
    entry = None if no_cache else cache.key(
        ["derive", format.value, f"standalone={standalone}", f"right-angles={right_angles}", f"digits={digits}",
         f"steps={steps}", f"regressor={regressor}", f"floating-base={floating_base}", f"functions={functions}",
         f"short-names={short}", f"compact={compact.value}"],
        spec, data)
    found = cache.load(entry, _valid_entry(SUFFIXES[format.value], folder=format is Format.octave))
    if found is not None:
        files = found["files"]
        _say_notes(found["notes"])
        inputs = [spec, *(named for named, _, _ in found["reads"])]
    else:
        from lagrangegen.progress import progress

        with progress() as step, _interruptible():
            read, equations = _equations(spec, step, for_code=code or regressor, right_angles=right_angles, data=data,
                                          floating_base=floating_base, selecting=code, functions=asked)
            if regressor:
                _require_no_constraints(read, "--regressor")
            step(f"generating {format.value}")
            if regressor:
                from lagrangegen.emit.text import render_regressor_text
                files = {f"{equations.model.name}.txt": render_regressor_text(equations, digits)}
            else:
                files = _render(equations, format, standalone, digits, step, steps, short, compact.value)
        inputs = _inputs_of(spec, read)
        cache.store(entry, {"files": files, "notes": _say_notes(read.notes)}, read.files)
    if output is None:
        if len(files) > 1:
            raise typer.BadParameter(f"--format {format.value} writes {len(files)} files: give a folder",
                                     param_hint="--output")
        _say("".join(files.values()))
    else:
        from lagrangegen.emit.output import destinations, write_files

        write_files(destinations(output, files), protected=inputs)


def _valid_entry(suffixes: tuple[str, ...], folder: bool = False):
    """What a cache entry of `derive` must hold: the files derive writes (`folder`: any number
    of one suffix), and its notes."""
    from lagrangegen import cache

    named = cache.outputs_named(suffixes, folder)
    return lambda entry: named(entry) and _valid_notes(entry)


def _valid_report(entry: dict) -> bool:
    """What a cache entry of `check` must hold: its report, its verdict and its notes."""
    return (entry.get("files") == {} and isinstance(entry.get("report"), str) and isinstance(entry.get("ok"), bool)
            and _valid_notes(entry))


def _valid_notes(entry: dict) -> bool:
    return isinstance(entry.get("notes"), list) and all(isinstance(n, str) for n in entry["notes"])


@app.command()
def check(spec: Path = typer.Argument(..., help="The system description (YAML)."),
          right_angles: bool = typer.Option(False, "--right-angles", help=RIGHT_ANGLES_HELP),
          exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP, hidden=True),
          floating_base: bool = typer.Option(False, "--floating-base", help=FLOATING_BASE_HELP),
          no_cache: bool = typer.Option(False, "--no-cache", help=NO_CACHE_HELP)) -> None:
    """Validate a description and verify the properties of its equations."""
    from lagrangegen import cache

    data = _read_description(spec)
    entry = None if no_cache else cache.key(["check", f"right-angles={right_angles}", f"floating-base={floating_base}"],
                                            spec, data)
    found = cache.load(entry, _valid_report)
    if found is None:
        reads, notes, report_text, ok = _checked(spec, right_angles, data, floating_base)
        found = {"files": {}, "report": report_text, "ok": ok, "notes": notes}
        cache.store(entry, found, reads)
    else:
        _say_notes(found["notes"])
    _say(found["report"])
    if not found["ok"]:
        raise typer.Exit(1)


def _checked(spec: Path, right_angles: bool, data: bytes, floating_base: bool = False):
    """(the description's files, its notes, the report of `check`, whether every property holds)."""
    from lagrangegen.check import check as check_equations
    from lagrangegen.progress import progress

    with progress() as step, _interruptible():
        read, equations = _equations(spec, step, right_angles=right_angles, data=data, floating_base=floating_base)
        report = check_equations(equations, step)
    notes = _say_notes(read.notes)
    n, m = report.degrees_of_freedom, len(report.inputs)
    if m == 0:
        actuation = "unactuated"
    elif report.actuated_rank < n:
        actuation = f"underactuated (rank B = {report.actuated_rank} < {n})"
    else:
        actuation = "fully actuated"
    held = (f" under {len(report.multipliers)} constraint equation{'s' * (len(report.multipliers) != 1)} "
            f"({', '.join(report.multipliers)})" if report.multipliers else "")
    lines = [f"{equations.model.name}: {n} degree{'s' * (n != 1)} of freedom ({', '.join(report.coordinates)}{held}), "
             f"{m} input{'s' * (m != 1)}{' (' + ', '.join(report.inputs) + ')' if m else ''}: {actuation}"]
    if report.sampled_parameters:
        lines.append(f"  parameters without default, sampled in [0.5, 2]: {', '.join(report.sampled_parameters)}")
    for finding in report.findings:
        lines.append(f"  {'ok  ' if finding.ok else 'FAIL'}  {finding.name}" + (f": {finding.detail}" if finding.detail else ""))
    return read.files, notes, "".join(line + "\n" for line in lines), report.ok


@app.command()
def simulate(
    spec: Path = typer.Argument(..., help="The system description (YAML) or a URDF robot."),
    duration: float = typer.Option(10.0, "--duration", help="Seconds to simulate."),
    initial: str = typer.Option("", "--initial", help="Initial values, e.g. \"q1=0.3, q2'=0\" (others 0)."),
    guess: str = typer.Option("", "--guess", help="With constraints: where assembling the rest of the initial "
                                                  "state starts, e.g. \"q2=0.5\" (not kept, as --initial's values are)."),
    inputs: list[str] = typer.Option([], "--input", help="An input as an expression of t, q, dot(q) and the "
                                                          "parameters, e.g. 'u1=0.5*sin(t)' (others 0)."),
    parameters: list[str] = typer.Option([], "--param", help="A parameter's value, e.g. 'm1=2' (else its default)."),
    method: Optional[str] = typer.Option(None, "--method", help="scipy's solve_ivp method [default: DOP853, or "
                                                                 "Radau where the system is stiff]."),
    rtol: Optional[float] = typer.Option(None, "--rtol", help="Relative tolerance [default: 1e-11]."),
    atol: Optional[float] = typer.Option(None, "--atol", help="Absolute tolerance [default: 1e-12]."),
    samples: Optional[int] = typer.Option(None, "--samples", help="Rows of output (100 per second by default; "
                                                                   "at most 1,000,000)."),
    time_limit: Optional[float] = typer.Option(None, "--time-limit", help="Seconds the integration may take "
                                                                           "[default: 600]."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="The run as CSV (else to standard output)."),
    plot: Optional[str] = typer.Option(None, "--plot", help="A plot of q, q' and the energy: .png, .svg or .pdf."),
    animate: Optional[str] = typer.Option(None, "--animate", help="The motion drawn: .gif or .mp4."),
    right_angles: bool = typer.Option(False, "--right-angles", help=RIGHT_ANGLES_HELP),
    exact_angles: bool = typer.Option(False, "--exact-angles", help=EXACT_ANGLES_HELP, hidden=True),
    floating_base: bool = typer.Option(False, "--floating-base", help=FLOATING_BASE_HELP),
) -> None:
    """Simulate the motion from the generated Python (scipy's solve_ivp), with a CSV, a plot and an animation."""
    from lagrangegen.simulate import Settings

    given = {"method": method, "rtol": rtol, "atol": atol, "time_limit": time_limit}  # (defaults: simulate's)
    settings = Settings(duration, initial, tuple(inputs), tuple(parameters), samples=samples, guess=guess,
                        **{key: value for key, value in given.items() if value is not None})
    for option, value, suffixes in (("--plot", plot, (".png", ".svg", ".pdf")), ("--animate", animate, (".gif", ".mp4"))):
        if value is not None and Path(value).suffix.lower() not in suffixes:
            raise typer.BadParameter(f"a file ending in {', '.join(suffixes)}", param_hint=option)
    try:
        from lagrangegen import plots, simulate as simulation
    except ImportError as error:
        raise SpecError(None, f"simulate needs scipy and matplotlib ({error.name} is missing): "
                              "pip install 'lagrangegen[sim]'") from None
    from lagrangegen.emit.output import destinations, write_files
    from lagrangegen.progress import progress

    with progress() as step, _interruptible():
        read, equations = _equations(spec, step, for_code=True, right_angles=right_angles, floating_base=floating_base)
        simulation.require_continuous_friction(read)
        simulation.prepare(equations, settings)  # every option read before anything runs
        _say_notes(read.notes)
        if animate is not None and not any(b.position is not None for b in equations.model.bodies):
            _say_notes([f"--animate: no animation written: no body of {equations.model.name} has a place to draw "
                        "(none has a centre of mass, a frame or a planar angle: its rotors turn about axes the "
                        "description does not place); the CSV and the plot are written"])
            animate = None
        run = simulation.simulate(equations, settings, step)
    # Drawn in a private temporary folder (removed whatever happens, Ctrl-C included: Python's
    # handler is back), then written with the CSV, all or nothing, as derive writes its files.
    outputs: dict[Path, str | bytes] = {}
    with progress() as step:
        for value, draw in ((plot, plots.plot), (animate, lambda r, p: plots.animate(r, p, step))):
            if value is not None:
                step(f"drawing {value}")
                outputs[Path(value)] = _drawn(draw, run, Path(value).suffix)
    text = plots.csv_text(run)
    if output is not None:
        outputs.update(destinations(output, {f"{equations.model.name}.csv": text}))
    write_files(outputs, protected=_inputs_of(spec, read))
    if output is None:
        _say(text)


@app.command()
def linearize(
    spec: Path = typer.Argument(..., help="The system description (YAML)."),
    at: str = typer.Option("", "--at", help="The point, e.g. \"theta=pi, x=0\" (coordinates and rates; others 0)."),
    inputs: str = typer.Option("", "--input", help="The inputs there, e.g. 'force=0' (others 0)."),
    format: PeopleFormat = typer.Option(PeopleFormat.text, "--format", "-f", help="Output format."),
    parameters: list[str] = typer.Option([], "--param", help="A parameter's value for the numbers, e.g. 'm=2' "
                                                             "(else its default)."),
    right_angles: bool = typer.Option(False, "--right-angles", help=RIGHT_ANGLES_HELP),
) -> None:
    """A and B of x' = A x + B u about a point, symbolically (systems of up to 4 coordinates), and
    at the parameters' values: the eigenvalues, stability and the controllability rank."""
    from lagrangegen.linearize import linearization_latex, linearization_text, linearized, numbers
    from lagrangegen.progress import progress
    from lagrangegen.simulate import parameter_values

    with progress() as step, _interruptible():
        read, equations = _equations(spec, step, right_angles=right_angles)
        _require_no_free_flyer(read, "linearize")
        found = linearized(equations, at, inputs)
        values = parameter_values(equations.model, parameters)
        numeric = numbers(found, values)
    _say_notes(read.notes)
    _say((linearization_text if format is PeopleFormat.text else linearization_latex)(equations, found, numeric))


@app.command()
def schema() -> None:
    """Print the JSON Schema (draft 2020-12) of a description, for editors that complete and check
    YAML as it is typed: lagrangegen schema > lagrangegen.schema.json, then in a description
    `# yaml-language-server: $schema=lagrangegen.schema.json`."""
    import json

    from lagrangegen.spec.keys import json_schema

    _say(json.dumps(json_schema(), indent=2) + "\n")


def _drawn(draw, run, suffix: str) -> bytes:
    """The picture's bytes, drawn into a file of a private temporary folder (matplotlib's
    animations write only to files)."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="lagrangegen-") as folder:
        path = Path(folder) / f"picture{suffix}"
        draw(run, path)
        return path.read_bytes()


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
