# Checks of the config files against workflow/schemas (fricjam.configuration): the
# workflow config here, before any other rule file reads it; the side-study configs in
# their rule files, through side_study_config. The check completes a config with the
# schema's defaults and reads numbers YAML 1.1 left as text (1e-3) at the places the
# schema types as numbers.
import os
import sys

import yaml

from fricjam.configuration import ConfigError, validate_config


def checked_config(data, schema, source="config"):
    """data, completed and checked by workflow/schemas/<schema>.

    A refused config ends the run before any job with the error alone: sys.exit prints
    just the message, where a WorkflowError would add the Snakefile line and a traceback.
    """
    path = os.path.join(workflow.basedir, "workflow", "schemas", schema)
    try:
        return validate_config(data, path, source)
    except ConfigError as error:
        sys.exit(str(error))


def side_study_file(name):
    """(path, data) of the side study `name`: config/<name>.yaml of the working
    directory, else the workflow's copy, with the top-level keys of config[name]
    (--config '<name>={key: value}') in place of the file's.

    The working directory comes first so that a user who edits the file in their checkout
    or run directory gets that edit; the workflow's copy serves runs elsewhere
    (--directory).
    """
    path = os.path.join("config", f"{name}.yaml")
    if not os.path.exists(path):
        path = os.path.join(workflow.basedir, "config", f"{name}.yaml")
    with open(path) as handle:
        data = yaml.safe_load(handle)
    data.update(config.get(name, {}))
    return path, data


def side_study_config(name):
    """(path, config) of the side study `name` (side_study_file), completed and checked by
    workflow/schemas/<name>.schema.yaml; a refused file ends the run (checked_config)."""
    path, data = side_study_file(name)
    return path, checked_config(data, f"{name}.schema.yaml", path)


def side_study_refusal(name):
    """(path, config, None) of the side study `name` like side_study_config, or (path,
    None, message) when its schema refuses it, so that the refusal stops only the runs that
    ask for the study's products (ga_geometry: its readings name protocol fields, which
    a file may use before the main schema lists them)."""
    path, data = side_study_file(name)
    schema = os.path.join(workflow.basedir, "workflow", "schemas", f"{name}.schema.yaml")
    try:
        return path, validate_config(data, schema, path), None
    except ConfigError as error:
        return path, None, str(error)


checked_config(config, "config.schema.yaml")
