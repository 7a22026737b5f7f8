"""``feasplan schema``: the JSON Schema of a problem file, checked with jsonschema against
every shipped problem and against shape errors the loader rejects."""

from __future__ import annotations

import json

import jsonschema
import pytest
import yaml
from paths import ROOT

from feasplan.cli import main
from feasplan.io.loader import load_problems, parse_yaml

SHIPPED = sorted((ROOT / "problems").glob("*.yaml"))


@pytest.fixture(scope="module")
def schema():
    return __import__("feasplan.io.schema", fromlist=["json_schema"]).json_schema()


def test_schema_command_prints_the_schema(capsys, schema):
    """`feasplan schema` prints valid JSON Schema (Draft 2020-12), the same as the API's."""
    assert main(["schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(json.dumps(schema))
    jsonschema.Draft202012Validator.check_schema(printed)


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_every_shipped_problem_file_validates(schema, path):
    """Each file in problems/ is valid against the schema (and loads without an error)."""
    data = parse_yaml(path.read_text(encoding="utf-8"))  # YAML 1.2 numbers, as editors read them
    jsonschema.validate(data, schema, cls=jsonschema.Draft202012Validator)
    assert all(item.ok for item in load_problems([str(path)]))


EXIT = {"name": "e", "robot": "planar2r", "task": "exit", "q_singular": [0, 0], "goal": [1.2, 0.6],
        "limits": {"joint_velocity": [2, 2]}}


@pytest.mark.parametrize("change", [
    {"gaol": [1.2, 0.6]},                                   # unknown key
    {"task": "trak"},                                       # unknown task
    {"goal": "far"},                                        # a string for a vector
    {"goal": [True, 0.6]},                                  # a bool for a number
    {"limits": {"joint_velocty": [2, 2]}},                  # unknown key in a section
    {"verify": {"controller": "closedloop"}},               # unknown word
    {"path": "lien"},
    {"trajectory": {"x": ["t", "0"], "duration": 1}},      # a track's key in an exit
    {"expect": "maybe"},
])
def test_shape_errors_fail_the_schema_and_the_loader(schema, tmp_path, change):
    """What the schema rejects, the loader rejects too (one model behind both)."""
    data = {**EXIT, **change}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, schema, cls=jsonschema.Draft202012Validator)
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    (item,) = load_problems([str(path)])
    assert not item.ok and "problem 'e'" in item.error


def test_a_list_file_validates(schema):
    """A file with problems: [...] is the other shape the schema allows; an empty list is not."""
    jsonschema.validate({"problems": [EXIT, {**EXIT, "name": "f"}]}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"problems": []}, schema)
