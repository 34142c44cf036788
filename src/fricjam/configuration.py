"""Checking the workflow's config files against their JSON schemas, with short errors.

``validate_config`` does what ``snakemake.utils.validate(config, schema)`` did (it fills
the schema's defaults the same way) and two things more:

- a string that is a number, at a place the schema types as a number, becomes one: YAML
  1.1 (PyYAML, hence Snakemake) reads ``1e-3`` and ``1.0e6`` as strings, because its
  floats need a dot and a sign in the exponent. Elsewhere (a setting's name, say) such
  text stays a string;
- a refused config raises ``ConfigError`` with a message of at most five lines: the
  place (``studies[0].N[0]``), the value found and what the failing rule allows, instead
  of jsonschema's report, which prints the whole failing subschema.

The schema stays the only source of the rules; this module only words its errors.

``expand_studies`` and ``packings_per_point`` read a validated config's ``studies`` as the
workflow does: its points ``(model, N, Na, mu)`` and the packings of each pack job.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import textwrap
from collections.abc import Iterable
from pathlib import Path
from typing import Any
from urllib.parse import urlparse
from urllib.request import url2pathname

import jsonschema
import yaml
from jsonschema import validators
from referencing import Registry, Resource

# A number as written in a config file: digits, an optional fraction, an optional exponent
# (so no "nan", "inf", "0x10" or "1_000", which float() would also read).
_NUMBER_TEXT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")

_TYPE_NAMES = {"integer": "an integer", "number": "a number", "string": "a string",
               "array": "a list", "object": "a mapping", "boolean": "true or false",
               "null": "null"}

_MESSAGE_WIDTH = 100  # characters per line of a ConfigError message
_RULE_LINES = 4  # lines for what the rule allows: the message has at most 1 + 4


class ConfigError(ValueError):
    """A config its schema refuses; the message names the place, the value and the rule."""


def point_key(model, N, Na, mu) -> str:
    """A point's folder in the workflow's paths: ``model/N{N}_Na{Na}_mu{mu}``."""
    return f"{model}/N{N}_Na{Na}_mu{mu}"


def format_mu(value) -> str:
    """``mu`` as written in paths (``%g`` style); ``ConfigError`` for a value ``%g`` would
    round."""
    text = "%g" % value
    if float(text) != float(value):
        raise ConfigError(f"config: studies: mu = {value!r} has more than 6 significant "
                          f"digits; paths write mu in %g style ({text}), which would merge "
                          "distinct values")
    return text


def expand_studies(studies) -> list[tuple[str, int, int, str]]:
    """Cross product of every study entry: sorted unique ``(model, N, Na, mu)`` tuples,
    ``mu`` as ``format_mu`` writes it.

    ``Na`` is 0 for cs and frictionless, ``mu`` is "0" for frictionless
    (workflow/INTERFACES.md): the schema forbids those keys there, so the zeros are the
    path convention, not defaults.
    """
    import itertools

    from .models import MODELS, get_model

    points = set()
    for entry in studies:
        model = entry["model"]
        descriptor = get_model(model)
        na_values = entry["Na"] if descriptor.asperities else [0]
        mu_values = [format_mu(m) for m in entry["mu"]] if descriptor.friction else ["0"]
        for n, na, mu in itertools.product(entry["N"], na_values, mu_values):
            points.add((model, int(n), int(na), mu))
    return sorted(points, key=lambda p: (MODELS.index(p[0]), p[1], p[2], float(p[3])))


def packings_per_point(studies, default: int) -> dict[tuple[str, int, int, str], int]:
    """Packings per pack job of every point: its entry's ``packings_per_seed``, else
    ``default`` (the config's top-level ``packings_per_seed``: a fallback to another key's
    value, which a schema ``default`` cannot state). ``ConfigError`` when two entries give
    one point two counts."""
    counts = {}
    for entry in studies:
        count = entry.get("packings_per_seed", default)
        for point in expand_studies([entry]):
            if counts.setdefault(point, count) != count:
                raise ConfigError(f"config: studies: point {point_key(*point)} gets "
                                  f"packings_per_seed {counts[point]} and {count} from two "
                                  "entries; give it one value")
    return counts


def validate_config(config: dict, schema_path: str | Path, source: str = "config") -> dict:
    """Check ``config`` against the JSON schema (YAML or JSON) at ``schema_path``.

    ``config`` is completed in place, like ``snakemake.utils.validate(..., set_default=True)``
    does: every missing key whose schema has a ``default`` gets a copy of it, in objects at
    any depth (also in list entries and in defaults just filled in), and numeric strings at
    number places become numbers (see the module docstring). Relative ``$ref``s resolve
    next to the schema file. ``source`` names the config in the error message.

    Returns ``config``. Raises ``ConfigError`` for the most relevant error (jsonschema's
    ``best_match``) when the schema refuses the config.
    """
    schema = _load_schema(Path(schema_path))
    validator = _completing_validator_class()(schema, registry=Registry(retrieve=_retrieve))
    error = jsonschema.exceptions.best_match(validator.iter_errors(config))
    if error is not None:
        raise ConfigError(_message(error, schema, source))
    return config


def _message(error: jsonschema.ValidationError, schema: dict, source: str) -> str:
    """The ConfigError message for ``error`` of the root ``schema``: at most five lines."""
    place = list(error.absolute_path)
    if error.validator == "required":
        missing = next(key for key in error.validator_value if key not in error.instance)
        head = f"{_place(place + [missing])} is missing"
    elif error.validator == "additionalProperties":
        unknown = _unknown_keys(error.instance, error.schema)[0]
        head = f"{_place(place + [unknown])} = {_show(error.instance[unknown])}"
    elif "propertyNames" in error.absolute_schema_path:
        # jsonschema checks a key name as the instance, at the path of its object
        head = f"{_place(place + [error.instance])} has an invalid key name"
    else:
        head = f"{_place(place)} = {_show(error.instance)}"
    # whole words only: enum values like small-small and patterns stay readable
    rule = textwrap.wrap(_rule(error, schema), _MESSAGE_WIDTH, initial_indent="  ",
                         subsequent_indent="    ", break_long_words=False,
                         break_on_hyphens=False, max_lines=_RULE_LINES, placeholder=" ...")
    return "\n".join([f"Invalid {source}: {head}", *rule])


def _rule(error: jsonschema.ValidationError, schema: dict) -> str:
    """What the rule that ``error`` breaks allows, with the condition it applies under."""
    if error.validator == "not" and "description" in error.schema:
        return error.schema["description"]  # the schema words each forbidden key itself
    return _allowed(error) + _condition(error, schema)


def _count(value: int, one: str, many: str) -> str:
    return f"{value} {one if value == 1 else many}"


# What a failing keyword allows, in words, from the keyword's value in the schema
_WORDING = {
    "type": lambda v: "expected " + " or ".join(_TYPE_NAMES[name] for name in _as_list(v)),
    "enum": lambda v: "expected one of: " + ", ".join(repr(choice) for choice in v),
    "const": lambda v: f"expected {v!r}",
    "minimum": lambda v: f"expected a value >= {v}",
    "exclusiveMinimum": lambda v: f"expected a value > {v}",
    "multipleOf": lambda v: f"expected a multiple of {v}",
    "minItems": lambda v: "expected at least " + _count(v, "entry", "entries"),
    "minProperties": lambda v: "expected at least " + _count(v, "key", "keys"),
    "pattern": lambda v: f"expected text matching {v}",
    "required": lambda v: "required",
    "not": lambda v: "not allowed",
}


def _allowed(error: jsonschema.ValidationError) -> str:
    """What the failing keyword of ``error`` allows, in words."""
    if error.validator == "additionalProperties":
        return _unknown_key_hint(error.instance, error.schema)
    wording = _WORDING.get(error.validator)
    return wording(error.validator_value) if wording else error.message


def _unknown_key_hint(instance: dict, schema: dict) -> str:
    """'unknown key; did you mean ...?' for the first unknown key, else the allowed keys."""
    allowed = list(schema.get("properties", {}))
    close = difflib.get_close_matches(_unknown_keys(instance, schema)[0], allowed, n=1)
    if close:
        return f"unknown key; did you mean {close[0]!r}?"
    return "unknown key; allowed keys: " + (", ".join(allowed) or "none")


def _unknown_keys(instance: dict, schema: dict) -> list[str]:
    """Keys of ``instance`` that ``schema`` (with additionalProperties false) does not list."""
    known = schema.get("properties", {})
    return [key for key in instance if key not in known]


def _condition(error: jsonschema.ValidationError, schema: dict) -> str:
    """' when model is 'ga'' if ``error`` comes from the `then` of an if/then rule, else ''.

    Walks the error's schema path from the root; a path through a ``$ref`` (which the path
    does not record) stops the walk and gives ''.
    """
    node, condition = schema, ""
    for step in error.absolute_schema_path:
        if step == "then" and isinstance(node, dict) and "if" in node:
            condition = _describe_if(node["if"])
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return ""
    return condition


def _describe_if(if_schema: dict) -> str:
    """' when model is 'ga'' for an `if` that compares keys with constants, else ''."""
    tests = if_schema.get("properties", {})
    if set(if_schema) != {"properties"} or any(set(test) != {"const"} for test in tests.values()):
        return ""
    return " when " + " and ".join(f"{key} is {test['const']!r}" for key, test in tests.items())


def _place(path: Iterable[str | int]) -> str:
    """``studies[0].N[0]`` for the path ('studies', 0, 'N', 0); the top level by its key."""
    text = ""
    for step in path:
        if isinstance(step, int):
            text += f"[{step}]"
        else:
            text += f".{step}" if text else str(step)
    return text or "the top level"


def _show(value: Any, width: int = 60) -> str:
    """``repr(value)``, shortened to ``width`` characters (a whole study entry can be long)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def _as_list(value: Any) -> list:
    return value if isinstance(value, list) else [value]


# ------------------------------------------------------------ schema loading, completion


def _load_schema(path: Path) -> dict:
    """The schema at ``path``, with its ``$id`` set to the file, so relative refs resolve
    next to it (as in snakemake.utils.validate)."""
    schema = _read_yaml(path)
    schema["$id"] = path.resolve().as_uri()
    return schema


def _retrieve(uri: str) -> Resource:
    """The schema a ``$ref`` names by its file:// URI."""
    return Resource.from_contents(_read_yaml(Path(url2pathname(urlparse(uri).path))))


def _read_yaml(path: Path) -> Any:
    with open(path, encoding="utf-8") as handle:
        return yaml.safe_load(handle)


def _completing_validator_class() -> type:
    """Draft 2020-12 validator class whose `properties` and `items` keywords first complete
    the instance: defaults filled, numeric strings at number places converted."""
    base = validators.Draft202012Validator
    check_properties = base.VALIDATORS["properties"]
    check_items = base.VALIDATORS["items"]

    def properties(validator, properties, instance, schema):
        if validator.is_type(instance, "object"):
            for key, subschema in properties.items():
                # setdefault in the schema's key order, as snakemake's default filling
                if isinstance(subschema, dict) and "default" in subschema:
                    instance.setdefault(key, copy.deepcopy(subschema["default"]))
                if key in instance:
                    instance[key] = _number_from_text(instance[key], subschema)
        yield from check_properties(validator, properties, instance, schema)

    def items(validator, items, instance, schema):
        if validator.is_type(instance, "array"):
            for index, item in enumerate(instance):
                instance[index] = _number_from_text(item, items)
        yield from check_items(validator, items, instance, schema)

    return validators.extend(base, {"properties": properties, "items": items})


def _number_from_text(value: Any, subschema: Any) -> Any:
    """``value`` as a number if it is a finite numeric string and ``subschema`` types it as
    a number or integer; otherwise ``value`` unchanged.

    The number is a float, or an int where the schema allows only integers and the value
    is integral (``N: ["1e2"]`` gives 100, not 100.0, which would be written N100.0).
    """
    if not (isinstance(value, str) and isinstance(subschema, dict)):
        return value
    types = _as_list(subschema.get("type", []))
    if not {"number", "integer"} & set(types) or not _NUMBER_TEXT.fullmatch(value):
        return value
    number = float(value)
    if not math.isfinite(number):
        return value
    if "number" not in types and number.is_integer():
        return int(number)
    return number
