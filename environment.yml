# Conda environment for nonholonomic (the README's `make` commands use a plain venv instead).
#   conda env create -f environment.yml && conda activate nonholonomic
name: nonholonomic
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - control>=0.10.1
  - numpy>=1.24
  - scipy>=1.10
  - sympy>=1.12
  - numba>=0.59
  - matplotlib>=3.7
  - ipywidgets>=8.1
  - jupyterlab>=4.0
  - pytest>=8
  - nbmake>=1.5
  - pytest-xdist>=3.5
  - hypothesis>=6.100
  - ruff>=0.5
  - pip
  - pip:
      - -e .
