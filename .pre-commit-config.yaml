# pre-commit hooks: the same three gates CI runs (tests/test_gates.py), with the tools pinned in
# envs/requirements.txt (install them with: pip install -c envs/requirements.txt -e '.[test]').
# `language: system` uses the environment's ruff/mypy/snakefmt, so the hooks need no download.
#   pip install pre-commit && pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy (src/)
        entry: mypy
        language: system
        pass_filenames: false
        files: ^src/
      - id: snakefmt
        name: snakefmt
        entry: snakefmt --check
        language: system
        files: (^Snakefile$|\.smk$)
