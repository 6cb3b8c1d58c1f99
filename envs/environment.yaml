# Conda environment for `snakemake --software-deployment-method conda` (every rule uses it).
# The versions are the pins of envs/requirements.txt (tests/test_envs.py keeps them in step
# with pyproject.toml); all packages come from PyPI through pip.
name: wavetime
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - snakemake==9.27.1
      - pandas==3.1.2
      - numpy==2.4.6
      - statsmodels==0.15.0
      - arch==8.0.0
      - scipy==1.17.1
      - matplotlib==3.11.2
      - pyarrow==26.0.1
      - numba==0.68.1
      - PyYAML==6.0.4
      - jsonschema==4.26.0
      - -e ../
