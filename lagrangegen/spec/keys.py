"""The keys of every mapping a description holds, and what each value is: the one place that both
the reader (spec/schema.py, spec/robot.py: unknown keys, required ones) and the JSON Schema of
`lagrangegen schema` (for editors that complete and check YAML as it is typed) read.

A value is a JSON Schema fragment, or the name of another mapping here (a reference). The reader
checks more than a schema can (names declared, shapes of vectors, expressions parsed): the
schema is what an editor can know before the description is read.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# The values' kinds, as JSON Schema.
EXPRESSION = {"type": ["string", "number"], "description": "an expression: numbers, declared names, + - * / **, "
                                                           "sin, cos, sqrt, ..., pi"}
NAME = {"type": "string", "pattern": "^[A-Za-z][A-Za-z0-9_]*$"}
NAMES = {"type": "array", "items": NAME}
TEXT = {"type": "string"}
VECTOR = {"type": "array", "items": EXPRESSION}
MATRIX = {"type": "array", "items": VECTOR}
ROTATION = {"type": "array", "description": "elementary rotations [[axis, angle], ...] (x, y or z), or a 3 x 3 matrix",
            "items": {"type": "array", "minItems": 2, "maxItems": 3, "items": EXPRESSION}}
BOOLEAN = {"type": "boolean"}
NAMES_OR_NAME = {"anyOf": [NAME, NAMES]}


def mapping_of(value) -> dict:
    """A mapping from declared names to `value`."""
    return {"type": "object", "propertyNames": NAME, "additionalProperties": value}


def list_of(value) -> dict:
    return {"type": "array", "items": value}


@dataclass(frozen=True)
class Keys:
    values: dict = field(default_factory=dict)  # key -> its value (a JSON Schema fragment or a Keys name)
    required: tuple[str, ...] = ()
    description: str = ""

    @property
    def allowed(self) -> tuple[str, ...]:
        return tuple(self.values)


_ORIGIN = {"xyz": VECTOR, "rpy": VECTOR}
_FRICTION = {"coulomb": EXPRESSION, "coulomb_smoothing": EXPRESSION}

KEYS: dict[str, Keys] = {
    "description": Keys({
        "name": NAME, "description": TEXT, "coordinates": NAMES,
        "parameters": mapping_of({"type": ["number", "null"]}),
        "inputs": mapping_of({"anyOf": [EXPRESSION, "input"]}),
        "gravity": VECTOR, "definitions": mapping_of(EXPRESSION), "bodies": mapping_of("body"),
        "gears": list_of("gear"), "springs": list_of("spring"), "dampers": list_of("damper"),
        "potential": list_of(EXPRESSION), "kinetic": list_of(EXPRESSION), "chain": "chain",
        "latex": mapping_of(TEXT), "frames": mapping_of("frame"), "constraints": list_of("constraint"),
        "independent": NAMES, "functions": NAMES, "units": {"type": "object", "additionalProperties": TEXT},
    }, required=("name",), description="A mechanical system described by its coordinates, bodies and forces"),
    "robot": Keys({
        "name": NAME, "description": TEXT, "urdf": TEXT, "base": {"enum": ["fixed", "floating"]},
        "parameters": mapping_of({"type": ["number", "null"]}), "gravity": VECTOR, "root": NAME,
        "tip": NAMES_OR_NAME, "motors": mapping_of("motor"), "damping": mapping_of(EXPRESSION),
        "coulomb": mapping_of(EXPRESSION), "coulomb_smoothing": mapping_of(EXPRESSION), "symbolic": NAMES,
        "frames": mapping_of("frame"), "right_angles": BOOLEAN, "constraints": list_of("constraint"),
        "independent": NAMES, "inputs": mapping_of({"anyOf": [EXPRESSION, "input"]}), "functions": NAMES,
        "units": {"type": "object", "additionalProperties": TEXT},
    }, required=("urdf",), description="A URDF robot, with overrides"),
    "input": Keys({"on": EXPRESSION, "torque": VECTOR, "force": VECTOR, "body": NAME, "at": VECTOR,
                   "axes": {"enum": ["world", "body"]}}),
    "frame": Keys({"body": NAME, "position": VECTOR, "rotation": ROTATION}, required=("body",)),
    "body": Keys({"mass": EXPRESSION, "com": VECTOR, "angle": EXPRESSION, "rotation": ROTATION,
                  "inertia": {"anyOf": [EXPRESSION, VECTOR, MATRIX]}, "frame": NAME, "parent": NAME,
                  "joint": "joint", "inertia_about": {"enum": ["com", "origin"]}, "first_moment": VECTOR}),
    "joint": Keys({"type": {"enum": ["revolute", "continuous", "prismatic", "fixed", "floating"]},
                   "coordinate": NAME, "axis": VECTOR, "origin": "joint origin", "motor": "motor",
                   "orientation": {"enum": ["zyx"]}, "coordinates": NAMES}, required=("type",)),
    "joint origin": Keys({**_ORIGIN, "xy": VECTOR, "angle": EXPRESSION},
                         description="xyz and rpy (spatial), or xy and angle (planar)"),
    "floating origin": Keys(dict(_ORIGIN)),
    "chain": Keys({"convention": {"enum": ["dh", "modified_dh"]}, "links": list_of("chain link"),
                   "base": "chain base"}, required=("convention", "links")),
    "chain base": Keys({"position": VECTOR, "rotation": ROTATION}),
    "chain link": Keys({"joint": {"enum": ["revolute", "prismatic"]}, "coordinate": NAME, "a": EXPRESSION,
                        "alpha": EXPRESSION, "d": EXPRESSION, "theta": EXPRESSION, "offset": EXPRESSION,
                        "mass": EXPRESSION, "com": VECTOR, "first_moment": VECTOR,
                        "inertia": {"anyOf": [VECTOR, MATRIX]}, "inertia_about": {"enum": ["com", "origin"]},
                        "motor": "motor", "damping": EXPRESSION, **_FRICTION}, required=("joint", "coordinate")),
    "motor": Keys({"inertia": EXPRESSION, "ratio": EXPRESSION}, required=("inertia",)),
    "gear": Keys({"driver": NAME, "driven": NAME, "ratio": EXPRESSION}, required=("driver", "driven", "ratio")),
    "spring": Keys({"stiffness": EXPRESSION, "on": EXPRESSION, "rest": EXPRESSION}, required=("stiffness", "on")),
    "damper": Keys({"coefficient": EXPRESSION, "on": EXPRESSION, **_FRICTION}, required=("on",)),
    "constraint": Keys({"name": NAME, "holonomic": {"anyOf": [EXPRESSION, VECTOR]},
                        "velocity": {"anyOf": [EXPRESSION, VECTOR]}, "loop": "loop", "axes": NAMES},
                       required=("name",)),
    "loop": Keys({"a": "loop end", "b": "loop end"}, required=("a", "b")),
    "loop end": Keys({"body": NAME, "point": VECTOR}, required=("body", "point")),
}


def json_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a description: a system's or a URDF robot's."""
    definitions = {name.replace(" ", "_"): _object(keys) for name, keys in KEYS.items()}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://lagrangegen.invalid/description.schema.json",
        "title": "lagrangegen description",
        "description": "A system for `lagrangegen derive`: its coordinates, bodies and forces, or a URDF robot.",
        "oneOf": [{"$ref": "#/$defs/description"}, {"$ref": "#/$defs/robot"}],
        "$defs": definitions,
    }


def _object(keys: Keys) -> dict:
    out = {"type": "object", "properties": {key: _value(value) for key, value in keys.values.items()},
           "additionalProperties": False}
    if keys.required:
        out["required"] = list(keys.required)
    if keys.description:
        out["description"] = keys.description
    return out


def _value(value):
    """A value with its references to other mappings resolved to $refs."""
    if isinstance(value, str):
        return {"$ref": f"#/$defs/{value.replace(' ', '_')}"}
    if isinstance(value, dict):
        return {key: _value(v) if key in ("items", "additionalProperties") else
                [_value(x) for x in v] if key == "anyOf" else v for key, v in value.items()}
    return value
