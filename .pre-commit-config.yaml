# pre-commit install    (then the hooks run on the files of each commit)
# pre-commit run --all-files
# CI runs the same checks without pre-commit: .ci/lint.
repos:
  # Keep rev at the ruff pinned in requirements.txt.
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7
    hooks:
      - id: ruff-check
      - id: ruff-format
  - repo: local
    hooks:
      # The chapters' code cells, through jupytext (.ci/lint-chapters).
      # Uses the jupytext and ruff of the active environment.
      - id: chapters
        name: ruff on the chapters' code cells
        entry: .ci/lint-chapters
        language: system
        files: ^book/[^/]+\.md$
