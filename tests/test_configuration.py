"""fricjam.configuration: schema errors in a few lines, numbers written 1e-3, defaults.

Every test calls validate_config on a config built here against the workflow's schemas,
so none starts Snakemake.
"""

import copy
from pathlib import Path

import pytest

from fricjam.configuration import ConfigError, validate_config

SCHEMAS = Path(__file__).resolve().parents[1] / "workflow" / "schemas"
MAIN = SCHEMAS / "config.schema.yaml"
STABILITY = SCHEMAS / "stability.schema.yaml"
SPEED_ACCURACY = SCHEMAS / "speed_accuracy.schema.yaml"


def studies():
    return [{"model": "frictionless", "N": [6]},
            {"model": "ga", "N": [6], "Na": [16], "mu": [0.1]},
            {"model": "cs", "N": [6], "mu": [0.1]}]


def stability_study():
    return {"points": [{"model": "ga", "N": [6], "Na": [16], "mu": [0.1]}],
            "friction": {"Na": [16], "mu": [0.1]}}


def speed_accuracy_study():
    return {"points": [{"model": "cs", "N": 6, "mu": [0.1]}],
            "settings": {"strict": {"kind": "strict", "protocol": {"vtol": 1e-16}},
                         "default": {}}}


def error_lines(config, schema=MAIN, source="config"):
    """The lines of the ConfigError that validate_config raises for config."""
    with pytest.raises(ConfigError) as raised:
        validate_config(config, schema, source)
    lines = str(raised.value).splitlines()
    assert 2 <= len(lines) <= 5, lines
    return lines


# (id, top-level keys to set, the ConfigError message)
MAIN_ERRORS = [
    ("type", {"seeds": "two"}, ["Invalid config: seeds = 'two'", "  expected an integer"]),
    ("type-or-null", {"fig1": {"max_rattlers": "few"}},
     ["Invalid config: fig1.max_rattlers = 'few'", "  expected an integer or null"]),
    ("enum", {"analysis": {"rattler_rule": "iterated"}},
     ["Invalid config: analysis.rattler_rule = 'iterated'",
      "  expected one of: 'constraints', 'paper'"]),
    ("minimum", {"studies": [{"model": "frictionless", "N": [0]}]},
     ["Invalid config: studies[0].N[0] = 0", "  expected a value >= 2"]),
    ("exclusiveMinimum", {"protocol": {"dphi": 0}},
     ["Invalid config: protocol.dphi = 0", "  expected a value > 0"]),
    ("multipleOf", {"studies": [{"model": "frictionless", "N": [6, 7]}]},
     ["Invalid config: studies[0].N[1] = 7", "  expected a multiple of 2"]),
    ("minItems", {"studies": []}, ["Invalid config: studies = []", "  expected at least 1 entry"]),
    ("required", {"studies": [{"model": "cs", "mu": [0.1]}]},
     ["Invalid config: studies[0].N is missing", "  required"]),
    ("unknown-key-close-name", {"analysis": {"xi_bin": 20}},
     ["Invalid config: analysis.xi_bin = 20", "  unknown key; did you mean 'xi_bins'?"]),
    ("unknown-key-no-close-name", {"bogus": 1},
     ["Invalid config: bogus = 1",
      "  unknown key; allowed keys: packings_per_seed, seeds, protocol, analysis, figures, "
      "modes, response,", "    fig1, finite_size, speed_accuracy, stability, studies"]),
    ("if-ga-then-required", {"studies": [{"model": "ga", "N": [6], "Na": [16]}]},
     ["Invalid config: studies[0].mu is missing", "  required when model is 'ga'"]),
    ("if-cs-then-no-Na", {"studies": [{"model": "cs", "N": [6], "Na": [16], "mu": [1]}]},
     ["Invalid config: studies[0].Na = [16]", "  cs has no asperities: omit Na"]),
    ("if-frictionless-then-no-mu", {"studies": [{"model": "frictionless", "N": [6], "mu": [1]}]},
     ["Invalid config: studies[0].mu = [1]", "  frictionless disks have mu = 0: omit mu"]),
]


@pytest.mark.parametrize("changes, expected", [case[1:] for case in MAIN_ERRORS],
                         ids=[case[0] for case in MAIN_ERRORS])
def test_main_config_error_names_place_value_and_rule(changes, expected):
    assert error_lines({"studies": studies(), **changes}) == expected


def test_required_top_level_key_is_named():
    assert error_lines({}) == ["Invalid config: studies is missing", "  required"]


def test_long_value_is_shortened():
    entry = {"model": "ga", "N": [6], "Na": [16], "mu": [0.1], "packings_per_seed": 2,
             "Nz": list(range(40))}
    head = error_lines({"studies": [entry]})[0]
    assert head.startswith("Invalid config: studies[0].Nz = [0, 1, 2,") and head.endswith("...")
    assert len(head) < 100


def test_side_study_errors_name_the_file():
    study = stability_study()
    study["points"].append({"model": "cs", "N": [6], "Na": [8], "mu": [1]})
    assert error_lines(study, STABILITY, "config/stability.yaml") == [
        "Invalid config/stability.yaml: points[1].Na = [8]", "  cs has no asperities: omit Na"]


def test_error_inside_a_ref_to_another_schema():
    """speed_accuracy settings take the main schema's protocol section by $ref."""
    study = speed_accuracy_study()
    study["settings"]["default"] = {"protocol": {"vtoll": 1e-14}}
    assert error_lines(study, SPEED_ACCURACY) == [
        "Invalid config: settings.default.protocol.vtoll = 1e-14",
        "  unknown key; did you mean 'vtol'?"]


def test_setting_names_and_count():
    study = speed_accuracy_study()
    study["settings"]["bad name"] = {}
    assert error_lines(study, SPEED_ACCURACY) == [
        "Invalid config: settings.bad name has an invalid key name",
        "  expected text matching ^[A-Za-z0-9][A-Za-z0-9_.+-]*$"]
    study["settings"] = {}
    assert error_lines(study, SPEED_ACCURACY) == [
        "Invalid config: settings = {}", "  expected at least 1 key"]


# ------------------------------------------------------------------- numbers as text


def test_numbers_yaml_left_as_text_become_floats_at_number_places():
    config = {"studies": [{"model": "cs", "N": [6], "mu": ["1e-3", "1.0e-6", "2E5"]}],
              "response": {"mu": ["1e-3"], "dphi0": "1e-6"}}
    validate_config(config, MAIN)
    assert config["studies"][0]["mu"] == [0.001, 1e-6, 2e5]
    assert config["response"]["mu"] == [0.001] and config["response"]["dphi0"] == 1e-6
    assert all(type(mu) is float for mu in config["studies"][0]["mu"])


def test_converted_numbers_still_meet_the_rules():
    config = {"studies": [{"model": "cs", "N": [6], "mu": ["-2E5"]}]}
    assert error_lines(config) == ["Invalid config: studies[0].mu[0] = -200000.0",
                                   "  expected a value > 0"]


def test_integer_places_get_integers():
    config = {"studies": [{"model": "frictionless", "N": ["1e2"]}], "seeds": "2"}
    validate_config(config, MAIN)
    assert config["studies"][0]["N"] == [100] and type(config["studies"][0]["N"][0]) is int
    assert config["seeds"] == 2 and type(config["seeds"]) is int


def test_string_places_keep_numeric_text():
    study = speed_accuracy_study()
    study["default"] = "1e-3"
    study["settings"]["1e-3"] = {}
    validate_config(study, SPEED_ACCURACY)
    assert study["default"] == "1e-3"
    assert error_lines({"studies": studies(), "fig1": {"pair": "1e-3"}})[0] == (
        "Invalid config: fig1.pair = '1e-3'")


@pytest.mark.parametrize("text", ["abc", "nan", "inf", "1e999", "1_000", "0x10", " 1"])
def test_other_text_at_number_places_is_refused(text):
    config = {"studies": [{"model": "cs", "N": [6], "mu": [text]}]}
    assert error_lines(config) == [f"Invalid config: studies[0].mu[0] = {text!r}",
                                   "  expected a number"]


# ------------------------------------------------------------------- defaults


def test_defaults_fill_missing_keys_at_every_depth():
    config = validate_config({"studies": studies(), "analysis": {"xi_bins": 20}}, MAIN)
    assert config["seeds"] == 1 and config["packings_per_seed"] == 8
    assert config["protocol"] == {}
    # a section given keeps its keys and gets the missing ones
    assert config["analysis"] == {"xi_bins": 20, "rattler_rule": "constraints",
                                  "eigen_tolerance": 1e-12, "free_rotations": "exempt",
                                  "xi_split": 0.5}
    # a section filled in by default gets its own defaults in turn
    assert config["modes"] == {"omega_min": 1e-4, "omega_max": 100.0, "omega_bins": 60}
    assert config["fig1"]["max_rattlers"] == 0 and config["fig1"]["overlap"] == 1e-3
    assert config["studies"] == studies()  # entries have no defaults


def test_side_study_defaults():
    study = validate_config(stability_study(), STABILITY)
    assert study["seeds"] == 1 and study["friction"]["overlap"] == 1e-6
    study = validate_config(speed_accuracy_study(), SPEED_ACCURACY)
    assert (study["seed"], study["packings"], study["scale"]) == (0, 64, 1)
    assert (study["default"], study["alpha"], study["fidelity"]) == ("default", 0.05, {})
    assert study["resolution"] == {"phi": 0.005, "z_pp": 0.05, "rattler_fraction": 0.02,
                                   "p_xi_top": 0.02, "nu": 0.01, "lost_fraction": 0.05}
    # every setting (a value of an additionalProperties mapping) gets its defaults; a
    # point's packings stay absent: their default is the top-level packings (plan_study)
    every = ["ga", "cs", "frictionless"]
    assert study["settings"] == {
        "strict": {"kind": "strict", "models": every, "max_packings": {},
                   "protocol": {"vtol": 1e-16}},
        "default": {"kind": "protocol", "models": every, "max_packings": {}, "protocol": {}}}
    assert "packings" not in study["points"][0]


def test_defaults_are_fresh_copies():
    first = validate_config({"studies": studies()}, MAIN)
    first["response"]["mu"].append(5)
    assert validate_config({"studies": studies()}, MAIN)["response"]["mu"] == [0.001, 1]


@pytest.mark.parametrize("config, schema", [
    ({"studies": studies()}, MAIN),
    ({"studies": studies(), "analysis": {"xi_bins": 20}, "fig1": {"N": 8}}, MAIN),
    (stability_study(), STABILITY),
    (speed_accuracy_study(), SPEED_ACCURACY),
], ids=["main-minimal", "main-partial-sections", "stability", "speed-accuracy"])
def test_defaults_as_snakemake_validate(config, schema):
    """Same keys, order, values and types as snakemake.utils.validate(set_default=True)."""
    snakemake_utils = pytest.importorskip("snakemake.utils")
    expected = copy.deepcopy(config)
    snakemake_utils.validate(expected, str(schema))
    completed = validate_config(copy.deepcopy(config), schema)
    assert repr(completed) == repr(expected)
