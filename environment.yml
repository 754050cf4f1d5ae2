# Conda users: `conda env create -f environment.yml && conda activate shaperep && pip install -e . --no-deps`
# Keep in step with pyproject.toml [project.dependencies] (tests/test_packaging.py checks it);
# for the tests also: pip install -e '.[test]'.
name: shaperep
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy>=1.26
  - scipy>=1.11
  - libigl>=2.6
  - pandas>=2.1
  - matplotlib>=3.8
  - snakemake>=9
  - pooch>=1.8
  - threadpoolctl>=3.2
  - jsonschema>=4
  - pyyaml>=6
  - qdldl-python>=0.1.7
  - pymetis>=2023.1
  - robust-laplacian>=1.1
  - plotly>=5
  - snakemake-executor-plugin-slurm>=1.0
  - pip
  - pip:
      - DracoPy>=2.2   # Draco on the rate–distortion figure (a PyPI wheel; not on conda-forge)
      # PARDISO for the eigen engine above 20 000 unknowns, where MKL has wheels
      - "mkl>=2023; sys_platform == 'linux' and platform_machine == 'x86_64'"
