# Conda environment for `snakemake --sdm conda`; the same minimum versions as pyproject.toml
# (tests/test_envs.py). fricjam itself is installed by fricjam.post-deploy.sh beside this file.
name: fricjam
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - numpy>=1.26
  - scipy>=1.11
  - numba>=0.59
  - xarray>=2024.1
  - netcdf4>=1.6.5
  - pandas>=2.1
  - matplotlib-base>=3.8
  - snakemake-minimal>=8.20
  - jsonschema>=4.18
  - pip
