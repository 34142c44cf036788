# Checks of the config files against workflow/schemas (fricjam.configuration): the
# workflow config here, before any other rule file reads it; the side-study configs in
# their rule files. The check completes a config with the schema's defaults and reads
# numbers YAML 1.1 left as text (1e-3) at the places the schema types as numbers.
import os
import sys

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


checked_config(config, "config.schema.yaml")
