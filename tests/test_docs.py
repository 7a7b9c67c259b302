"""The README and docs/ cannot drift from the tool: every command and every YAML block in them runs.

What each fenced block is (docs/testing.md, "Documents are tested"):
- ```yaml: a description. A first line `# FILE.yaml` writes it to FILE.yaml in the document's
  working folder, for the commands after it; `# part of specs/X.yaml` says it is a passage of that
  example, which must then hold its lines as written. Every other block, and every file no command
  of the document names, must pass `lagrangegen check`.
- ```console: commands after `$ `, run by bash in order in the working folder (a copy of specs/
  and the robots' URDFs a block names beside it); the lines after a command are its output, each
  found in order (`...` skips lines, a line ending in `...` matches a line that starts so); a
  trailing `# exit status N` is the status it must end with, else 0.
- ```python: run in order in one namespace per document, in the working folder.
- ```sh: what the tests cannot run inside themselves (installs, the test suite, benchmarks, long
  sweeps): each command checked against what it names (the extras, the benchmark's options, the
  tests it selects); the README's install line runs as written in test_readme_install_line.
- ```c, ```cpp: a source file, written to the file its first line names (`// main.c`) for the
  commands after it (which compile and run it).
- ```text: formulas, synopses and output, not run; no command may hide in one, nor in an
  indented block.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import ROOT, SPECS

DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
KINDS = {"yaml", "console", "python", "sh", "text", "c", "cpp"}
COMMAND_WORDS = ("lagrangegen ", "$ ", "python ", "python3 ", "pip ", "bash ", "pytest ")


@dataclass(frozen=True)
class Block:
    document: Path
    line: int  # of the opening fence, 1-based
    kind: str
    text: str

    @property
    def where(self) -> str:
        return f"{self.document.relative_to(ROOT)}:{self.line}"


def blocks(document: Path) -> list[Block]:
    found, lines = [], document.read_text().splitlines()
    k = 0
    while k < len(lines):
        opening = re.match(r"^```(\S*)\s*$", lines[k])
        if opening:
            end = next(j for j in range(k + 1, len(lines)) if lines[j].startswith("```"))
            found.append(Block(document, k + 1, opening.group(1), "\n".join(lines[k + 1:end]) + "\n"))
            k = end
        k += 1
    return found


def _ids(document: Path) -> str:
    return str(document.relative_to(ROOT))


def test_every_block_is_one_the_tests_know():
    run = [command for d in DOCUMENTS for b in blocks(d) if b.kind == "console" for command, _, _ in _commands(b)]
    for document in DOCUMENTS:
        for block in blocks(document):
            assert block.kind in KINDS, f"{block.where}: a block of kind {block.kind!r}; name one of {sorted(KINDS)}"
            if block.kind == "text":  # a synopsis: a line without placeholders must be a command run somewhere
                commands = [line.strip() for line in block.text.splitlines() if line.startswith(COMMAND_WORDS)
                            and not re.search(r"\b(SPEC|ROBOT)\b|\[", line)]
                unrun = [c for c in commands if not any(r.startswith(c) for r in run)]
                assert not unrun, f"{block.where}: commands in a text block that no console block runs: {unrun}"
        outside, fenced = [], False
        for number, line in enumerate(document.read_text().splitlines(), 1):
            fenced ^= line.startswith("```")
            command = re.sub(r"^([A-Z_]+=\S*\s+)+", "", line.strip())  # (after the environment's settings)
            if not fenced and line.startswith("    ") and command.startswith(COMMAND_WORDS):
                outside.append(f"{document.name}:{number}: {line.strip()}")
        assert not outside, f"commands in indented blocks are never run: {outside}"


def test_links_and_pictures_are_there():
    for document in DOCUMENTS:
        text = document.read_text()
        targets = re.findall(r"\]\(([^)#\s]+)[^)]*\)", text) + re.findall(r'<img src="([^"]+)"', text)
        for target in targets:
            if "://" not in target:
                assert (document.parent / target).exists(), f"{document.name}: {target} does not exist"
    readme = (ROOT / "README.md").read_text()
    assert len(readme) <= 12_000, f"the README is the front door: {len(readme)} characters, at most 12,000"
    for picture in re.findall(r'<img src="([^"]+\.png)"', readme):
        assert (ROOT / picture).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _urdf(name: str) -> Path:
    """A robot's URDF that a block names (`urdf: ur5_robot.urdf`), from example-robot-data."""
    from lagrangegen.examples import robots_folder

    folder = robots_folder()
    if folder is None:
        pytest.skip("example-robot-data is not installed")
    found = sorted(Path(folder).rglob(name))
    assert found, f"{name}: not among example-robot-data's URDFs"
    return found[0]


class Folder:
    """A document's working folder: specs/ copied in, the shim that runs this checkout's lagrangegen."""

    def __init__(self, root: Path):
        self.root = root
        shutil.copytree(SPECS, root / "specs")
        shim = root / ".bin"
        shim.mkdir()
        (shim / "lagrangegen").write_text(  # as the installed script is: its usage lines name `lagrangegen`
            f"#!{sys.executable}\nimport sys\nfrom lagrangegen.launch import main\nsys.argv[0] = 'lagrangegen'\nmain()\n")
        (shim / "lagrangegen").chmod(0o755)
        self.environment = {**os.environ, "PATH": f"{shim}{os.pathsep}{os.environ['PATH']}",
                            "LAGRANGEGEN_CACHE_DIR": str(root / ".cache"), "COLUMNS": "100",
                            "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
        self.unchecked: dict[str, Block] = {}  # the descriptions written that no command has named yet

    def write(self, block: Block) -> None:
        first = block.text.splitlines()[0]
        for urdf in re.findall(r"^urdf:\s*(\S+\.urdf)", block.text, re.M):
            if not (self.root / urdf).exists():
                shutil.copy(_urdf(Path(urdf).name), self.root / urdf)
        part = re.match(r"#\s*part of (specs/[\w.-]+\.yaml)\s*$", first)
        if part:
            example = (ROOT / part.group(1)).read_text()
            passage = block.text.split("\n", 1)[1]
            assert passage in example, f"{block.where}: not a passage of {part.group(1)} as it is written now"
            return
        named = re.match(r"#\s*([\w.-]+\.yaml)\s*$", first)
        name = named.group(1) if named else f"block_{block.line}.yaml"
        (self.root / name).write_text(block.text)
        self.unchecked[name] = block

    def run(self, block: Block) -> None:
        for command, expected, status in _commands(block):
            self.unchecked = {name: b for name, b in self.unchecked.items() if name not in command}
            _require_the_tools_of(command)
            done = subprocess.run(["bash", "-c", command], cwd=self.root, env=self.environment,
                                  capture_output=True, text=True, timeout=300)
            said = done.stdout + done.stderr
            assert done.returncode == status, f"{block.where}: `{command}` exited {done.returncode}:\n{said}"
            _contains_in_order(said, expected, f"{block.where}: `{command}`")

    def check_the_rest(self) -> None:
        for name, block in self.unchecked.items():
            done = subprocess.run(["bash", "-c", f"lagrangegen check {shlex.quote(name)}"], cwd=self.root,
                                  env=self.environment, capture_output=True, text=True, timeout=300)
            assert done.returncode == 0, f"{block.where}: `lagrangegen check` of this block:\n{done.stdout}{done.stderr}"


def _require_the_tools_of(command: str) -> None:
    """Compilers, Octave and Eigen's headers: tests/run.sh installs them; elsewhere a document that
    needs one is skipped (in CI, a failure)."""
    missing = [tool for tool in ("gcc", "g++", "octave") if re.search(rf"(^|&& |; )\s*{re.escape(tool)} ", command)
               and shutil.which(tool) is None]
    if "/usr/include/eigen3" in command and not Path("/usr/include/eigen3/Eigen/Core").exists():
        missing.append("Eigen 3 (libeigen3-dev)")
    if missing and not os.environ.get("CI"):
        pytest.skip(f"{', '.join(missing)} not installed (tests/run.sh installs it)")


def _commands(block: Block):
    """(command, its output lines as shown, the exit status it must end with) of a console block."""
    entries = []
    for line in block.text.splitlines():
        if line.startswith("$ "):
            command = line[2:]
            shown = re.search(r"\s+#\s*exit status (\d+)\s*$", command)
            entries.append([command[:shown.start()] if shown else command, [], int(shown.group(1)) if shown else 0])
        else:
            assert entries, f"{block.where}: a console block starts with a command (`$ ...`)"
            entries[-1][1].append(line)
    return entries


def _contains_in_order(said: str, expected: list[str], what: str) -> None:
    lines = [line.rstrip() for line in said.splitlines()]
    at, skipping = 0, False
    for wanted in (line.rstrip() for line in expected):
        if wanted.strip() == "...":
            skipping = True
            continue
        if not wanted.strip():
            continue
        matches = (lambda line: line.startswith(wanted[:-3].rstrip())) if wanted.endswith("...") else \
            (lambda line: line == wanted)
        if skipping:  # the first line at or after `at` that matches
            found = next((k for k in range(at, len(lines)) if matches(lines[k])), None)
        else:  # the next line that is not blank must match
            while at < len(lines) and not lines[at].strip():
                at += 1
            found = at if at < len(lines) and matches(lines[at]) else None
        assert found is not None, f"{what}: the output shown has {wanted!r} where the tool says:\n{said}"
        at, skipping = found + 1, False


@pytest.mark.parametrize("document", [d for d in DOCUMENTS if any(b.kind in ("yaml", "console", "python")
                                                                   for b in blocks(d))], ids=_ids)
def test_the_document_runs_as_written(document, tmp_path, monkeypatch):
    folder = Folder(tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    namespace: dict = {"__name__": "__docs__"}
    for block in blocks(document):
        if block.kind == "yaml":
            folder.write(block)
        elif block.kind == "console":
            folder.run(block)
        elif block.kind in ("c", "cpp"):
            named = re.match(r"//\s*([\w.-]+)\s*$", block.text.splitlines()[0])
            assert named, f"{block.where}: a source block names its file on its first line (// main.c)"
            (tmp_path / named.group(1)).write_text(block.text)
        elif block.kind == "python":
            for module in [p.stem for p in tmp_path.glob("*.py")]:
                sys.modules.pop(module, None)  # the files this document wrote, not another test's
            exec(compile("\n" * block.line + block.text, str(document), "exec"), namespace)
    folder.check_the_rest()


def _sh_commands(document: Path):
    for block in blocks(document):
        if block.kind == "sh":
            for line in block.text.replace("\\\n", " ").splitlines():
                for command in filter(None, (c.strip() for c in line.split("&&"))):
                    if not command.startswith("#"):
                        yield block, command


def _pyproject_extras() -> set[str]:
    return set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])


def _benchmark_options() -> set[str]:
    source = (ROOT / "benchmarks" / "run.py").read_text()
    return set(re.findall(r'add_argument\("(--[\w-]+)"', source))


@pytest.mark.parametrize("document", [d for d in DOCUMENTS if any(b.kind == "sh" for b in blocks(d))], ids=_ids)
def test_set_up_commands_name_what_exists(document):
    """The installs, the test command, benchmarks and long sweeps: each names extras, options and
    tests that exist (pytest collects at least one test for each selection)."""
    ci = (ROOT / ".ci" / "run").read_text()
    for block, command in _sh_commands(document):
        words = shlex.split(command, comments=True)
        environment = {}
        while words and re.match(r"^[A-Z_]+=", words[0]):
            key, value = words.pop(0).split("=", 1)
            environment[key] = value
        program = words[0]
        if program.endswith("pip") or words[1:3] == ["-m", "pip"]:
            for extra in re.findall(r"\.\[([\w,]+)\]", command):
                unknown = set(extra.split(",")) - _pyproject_extras()
                assert not unknown, f"{block.where}: `{command}` names extras pyproject.toml lacks: {unknown}"
        elif words[:2] == ["bash", "tests/run.sh"]:
            assert "bash tests/run.sh" in ci, f"{block.where}: CI (.ci/run) must run the command the docs give"
        elif words[1:2] == ["benchmarks/run.py"]:
            unknown = {w for w in words[2:] if w.startswith("--")} - _benchmark_options()
            assert not unknown, f"{block.where}: benchmarks/run.py has no options {unknown}"
        elif words[1:3] == ["-m", "pytest"]:
            for path in (w for w in words[3:] if w.startswith("tests/")):
                assert (ROOT / path.split("::")[0]).exists(), f"{block.where}: {path} does not exist"
            selection = [w for w in words[3:] if w not in ("-q", "-x")]
            done = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:randomly",
                                   *selection], cwd=ROOT, capture_output=True, text=True,
                                  env={**os.environ, **environment}, timeout=300)
            assert re.search(r"^\d+(/\d+)? tests? (collected|selected)|^\S+::", done.stdout, re.M), \
                f"{block.where}: `{command}` selects no test:\n{done.stdout[-2000:]}{done.stderr[-2000:]}"
        elif program == "python3" and words[1:3] == ["-m", "venv"] or program.endswith("lagrangegen"):
            assert document.name == "README.md", f"{block.where}: `{command}` belongs in a console block"
        else:
            pytest.fail(f"{block.where}: `{command}`: the tests do not know this command; run it in a console "
                        "block, or teach test_set_up_commands_name_what_exists what it names")


def test_readme_install_line(tmp_path):
    """The README's first command, as written, in a copy of this checkout: a fresh virtual
    environment installs from the package index and derives the example; the installed tool then
    writes C from another folder, on the templates and tables its installation carries."""
    (install,) = [command for command in (b.text.strip() for b in blocks(ROOT / "README.md") if b.kind == "sh")
                  if "pip install" in command]
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    clone = tmp_path / "lagrangegen"
    if tracked.returncode == 0 and tracked.stdout:
        for name in tracked.stdout.splitlines():
            if (ROOT / name).is_file():
                (clone / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, clone / name)
    else:
        shutil.copytree(ROOT, clone, ignore=shutil.ignore_patterns(".git", ".venv", "*.egg-info", "build"))
    environment = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "PYTHON"))}
    done = subprocess.run(["bash", "-c", install], cwd=clone, capture_output=True, text=True, timeout=900,
                          env=environment)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "D22 = I2 + lc2^2*m2" in done.stdout
    # A plain install (not editable) runs from any folder on the templates it carries: the
    # installed copy's, not the checkout's (design card: templates/ ships inside the wheel)
    (venv,) = {clone / word.split("/bin/")[0] for word in install.split() if "/bin/" in word}
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    written = subprocess.run([venv / "bin" / "lagrangegen", "derive", str(clone / "specs" / "two_link_planar.yaml"),
                              "-f", "c", "-o", "out/"], cwd=elsewhere, capture_output=True, text=True, env=environment)
    assert written.returncode == 0 and (elsewhere / "out" / "two_link_planar.c").exists(), written.stderr
    located = subprocess.run([venv / "bin" / "python", "-c", "import lagrangegen.emit.templating as t, lagrangegen.reserved"
                              " as r; print(t.template_folder(), r.__file__)"],
                             cwd=elsewhere, capture_output=True, text=True, env=environment, check=True)
    assert located.stdout.count(str(venv)) == 2, located.stdout  # the templates, and c_macros.txt beside reserved.py
    assert (Path(located.stdout.split()[0]) / "text" / "equations.txt.j2").is_file()
    assert (Path(located.stdout.split()[1]).parent / "c_macros.txt").is_file()
