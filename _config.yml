# Jupyter Book 1.x configuration (the book's sources are in book/).
title: "T-S fuzzy control of a 2-DoF arm: a reproduction"
author: The tspaper authors
copyright: "2026"
only_build_toc_files: true

execute:
  # Builds reuse outputs of unchanged notebooks; the cache is keyed on a hash
  # of the tspaper sources too (book/_ext/tspaper_cache.py). The tests force
  # execution (tests/book_build.py).
  execute_notebooks: cache
  timeout: 600
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - references.bib

# Binder and Colab buttons need a public repository URL, which this book
# does not have yet; without one Jupyter Book links to its own repository.
launch_buttons:
  binderhub_url: ""
  colab_url: ""

sphinx:
  local_extensions:
    tspaper_cache: book/_ext
    # MathJax from $TSPAPER_MATHJAX_DIR when set, so the HTML reads offline.
    tspaper_mathjax: book/_ext
    # {glue:table}: glued DataFrames numbered as tables, not as figures.
    tspaper_tables: book/_ext
  config:
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    numfig: true
    math_numfig: true
    math_eqref_format: "Eq. {number}"
    bibtex_reference_style: author_year
    html_show_copyright: false
    suppress_warnings: []
