"""envs/fricjam.yaml (the conda environment of `--sdm conda`) against pyproject.toml.

Both must name the same packages with the same minimum versions, so a job in the conda
environment runs the software the package declares. Names are compared in lower case;
two conda-forge names differ further, and the map below is the only place that knows it.
"""

import os
import re
import tomllib
from pathlib import Path

import yaml
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
ENV = ROOT / "envs" / "fricjam.yaml"

# PyPI name -> conda-forge name where they differ (matplotlib-base: without the Qt backend,
# snakemake-minimal: without the optional report/remote dependencies)
CONDA_NAME = {"matplotlib": "matplotlib-base", "snakemake": "snakemake-minimal"}
# a conda match spec as written in the file: name, then an optional ">=VERSION"
CONDA_SPEC = re.compile(r"^([A-Za-z0-9_.\-]+)\s*(?:>=\s*([0-9][A-Za-z0-9_.]*))?$")


def pyproject_minimums():
    """{conda name: minimum version} from [project] dependencies and requires-python."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    minimums = {"python": lower_bound(project["requires-python"], "requires-python")}
    for text in project["dependencies"]:
        requirement = Requirement(text)
        name = requirement.name.lower()
        minimums[CONDA_NAME.get(name, name)] = lower_bound(str(requirement.specifier), text)
    return minimums


def lower_bound(specifier, what):
    bounds = [s[2:] for s in specifier.split(",") if s.strip().startswith(">=")]
    assert len(bounds) == 1, f"{what}: expected exactly one '>=' bound"
    return bounds[0].strip()


def conda_environment():
    """({conda name: minimum version or None}, [pip entries]) from envs/fricjam.yaml."""
    env = yaml.safe_load(ENV.read_text())
    packages, pip = {}, []
    for entry in env["dependencies"]:
        if isinstance(entry, dict):
            pip.extend(entry["pip"])
            continue
        match = CONDA_SPEC.match(entry)
        assert match, f"{ENV.name}: cannot read the spec {entry!r}"
        packages[match.group(1).lower()] = match.group(2)
    return env, packages, pip


def test_conda_env_has_pyproject_packages_and_minimums():
    expected = pyproject_minimums()
    _, packages, _ = conda_environment()
    packages.pop("pip", None)  # installs fricjam itself (below)
    assert packages == expected


def test_conda_env_installs_this_package_from_the_checkout():
    env, _, pip = conda_environment()
    assert env["channels"] == ["conda-forge"]
    # no pip section: Snakemake copies the file under .snakemake/conda, so a relative path
    # there would point into .snakemake; the post-deploy script installs fricjam instead
    assert pip == []
    script = ENV.with_name("fricjam.post-deploy.sh")
    commands = [line for line in script.read_text().splitlines()
                if line.strip() and not line.lstrip().startswith("#")]
    assert commands[-1] == "python -m pip install --no-deps -e ."
    assert os.access(script, os.X_OK)


def test_spec_reader_rejects_other_operators():
    # the comparison above would silently drop an upper bound or an exact pin
    assert CONDA_SPEC.match("numpy>=1.26").groups() == ("numpy", "1.26")
    assert CONDA_SPEC.match("pip").groups() == ("pip", None)
    assert CONDA_SPEC.match("numpy==1.26") is None
    assert CONDA_SPEC.match("numpy>=1.26,<3") is None
