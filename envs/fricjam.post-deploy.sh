#!/usr/bin/env bash
# Run by `snakemake --sdm conda` once, inside the new environment of envs/fricjam.yaml and
# from the workflow's working directory (Snakemake copies the environment files under
# .snakemake/conda, so a relative path in them would point there): installs fricjam from
# that checkout, editable, with every dependency from conda.
set -euo pipefail
if ! grep -qs '^name = "fricjam"' pyproject.toml; then
    echo "fricjam.post-deploy.sh: run snakemake from the fricjam checkout ($PWD has no fricjam pyproject.toml)" >&2
    exit 1
fi
python -m pip install --no-deps -e .
