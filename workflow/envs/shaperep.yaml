# Software for every rule: the shaperep package itself (pip install -e . from the repo root).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
