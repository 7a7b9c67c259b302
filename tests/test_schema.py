"""`lagrangegen schema`: a valid JSON Schema (draft 2020-12) made from spec/keys.py, the table the
reader checks keys with; every description in specs/ validates against it; a mistyped key or a
wrong kind of value does not."""

from __future__ import annotations

import json

import pytest
import yaml

from conftest import SPECS
from lagrangegen.spec.source import compose_text

jsonschema = pytest.importorskip("jsonschema")


def as_json(node: yaml.Node):
    """A YAML node as an editor's YAML 1.2 reads it (`on:` is the key "on", not true)."""
    if isinstance(node, yaml.MappingNode):
        return {key.value: as_json(value) for key, value in node.value}
    if isinstance(node, yaml.SequenceNode):
        return [as_json(item) for item in node.value]
    if node.tag.endswith(":null"):
        return None
    if node.tag.endswith(":int"):
        return int(node.value)
    if node.tag.endswith(":float"):
        return float(node.value)
    if node.tag.endswith(":bool") and node.value.lower() in ("true", "false"):
        return node.value.lower() == "true"
    return node.value


@pytest.fixture(scope="module")
def validator(tmp_path_factory):
    from typer.testing import CliRunner

    from lagrangegen.cli import app

    result = CliRunner().invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.output)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.mark.parametrize("path", sorted(SPECS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_spec_validates(path, validator):
    data = as_json(compose_text(path.read_text(), str(path)))
    assert not list(validator.iter_errors(data)), [e.message for e in validator.iter_errors(data)][:3]


@pytest.mark.parametrize("text", [
    "name: a\ncoordinates: [x]\nbodies:\n  b: {masss: 1}\n",
    "name: a\ncoordinates: x\n",
    "name: a\ncoordinates: [x]\nchain: {convention: dh}\n",
    "coordinates: [x]\n",
    "name: a\nurdf: robot.urdf\nbodies: {}\n",
])
def test_mistakes_do_not_validate(text, validator):
    assert list(validator.iter_errors(as_json(compose_text(text, "bad.yaml"))))

