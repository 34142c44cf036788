"""The workflow's config schema mirrors the parameter records of the package: the protocol
section has one key per QuenchParameters field with its choices, and the analysis
defaults are the stages' own defaults (a test fails when one side changes alone)."""

import dataclasses
import inspect

import yaml

from fricjam.minimize import METHODS
from fricjam.models import GA_CORES, LARGE_ASPERITY_CONVENTIONS, LARGE_ASPERITY_SIZES
from fricjam.protocol import SEARCHES, STARTS, QuenchParameters
from fricjam.stages.aggregate import aggregate
from fricjam.stages.contacts import contact_dataset
from fricjam.stages.validate import StabilityParameters

from helpers import ROOT

SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
PROPERTIES = SCHEMA["properties"]


def test_protocol_keys_are_the_quench_parameters():
    schema = PROPERTIES["protocol"]["properties"]
    fields = {f.name: f for f in dataclasses.fields(QuenchParameters)}
    assert list(schema) == list(fields)
    for name, rule in schema.items():
        kind = type(fields[name].default)
        assert rule["type"] == {float: "number", int: "integer", str: "string"}[kind], name
        assert "default" not in rule  # absent keys stay absent: fricjam's default applies
    choices = {"start": STARTS, "search": SEARCHES, "minimizer": ("",) + tuple(METHODS),
               "large_asperities": LARGE_ASPERITY_CONVENTIONS, "ga_core": GA_CORES,
               "large_asperity_size": LARGE_ASPERITY_SIZES}
    for name, values in choices.items():
        assert tuple(schema[name]["enum"]) == tuple(values), name


def test_analysis_defaults_are_the_stages_defaults():
    schema = {name: rule["default"] for name, rule in
              PROPERTIES["analysis"]["properties"].items()}
    record = StabilityParameters()
    assert schema["rattler_rule"] == record.rattler_rule
    assert schema["eigen_tolerance"] == record.eigen_tolerance
    assert schema["xi_split"] == inspect.signature(contact_dataset).parameters[
        "xi_split"].default
    assert schema["xi_bins"] == inspect.signature(aggregate).parameters["xi_bins"].default


def test_frequency_bins_have_one_default():
    """The schema's modes section and the help of fricjam aggregate state the stage's
    FREQUENCY_BINS (the parser cannot import it: no numpy at start-up)."""
    from fricjam.cli import build_parser
    from fricjam.stages.aggregate_modes import FREQUENCY_BINS

    modes = PROPERTIES["modes"]["properties"]
    assert tuple(modes[k]["default"] for k in ("omega_min", "omega_max", "omega_bins")) == \
        FREQUENCY_BINS
    parser = build_parser()
    verbs = next(a for a in parser._actions if a.dest == "verb").choices
    helps = {a.dest: a.help for a in verbs["aggregate"]._actions}
    for name, value in zip(("omega_min", "omega_max", "omega_bins"), FREQUENCY_BINS):
        assert float(helps[name].rsplit(", ", 1)[1].rstrip(")")) == value, name


def model_enums(node):
    """Every ``enum`` of a ``model`` property anywhere in a loaded schema."""
    if isinstance(node, dict):
        rule = node.get("model")
        if isinstance(rule, dict) and "enum" in rule:
            yield rule["enum"]
        for value in node.values():
            yield from model_enums(value)
    elif isinstance(node, list):
        for value in node:
            yield from model_enums(value)


def test_every_schema_names_the_descriptors_models():
    """``model`` choices in every schema are model descriptors' names, and a study entry of
    the workflow config may name any of them."""
    from fricjam.models import MODELS

    for path in sorted((ROOT / "workflow" / "schemas").glob("*.schema.yaml")):
        for enum in model_enums(yaml.safe_load(path.read_text())):
            assert set(enum) <= set(MODELS), path.name
    studies = PROPERTIES["studies"]["items"]["properties"]["model"]["enum"]
    assert sorted(studies) == sorted(MODELS)
