# Jupyter Book 1.x configuration of the course
title: "Path Planning and Trajectory Optimization for Parallel Robots"
author: "The deltacourse authors"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - .venv/*
  - _build/*
  - tests/*
  - benchmarks/*
  - student/*
  - .pytest_cache/*
  - "**/.pytest_cache/*"
  - .ci/*
  - book/_vendor/*
  - book/_ext/*
  - "**/.ipynb_checkpoints/*"
  - README.md

execute:
  # executed notebooks are kept in _build/.jupyter_cache; tools/stale.py drops those the package's changes
  # concern and adds the ones make test executed
  execute_notebooks: cache
  timeout: 1200
  allow_errors: false
  stderr_output: remove
  exclude_patterns: []

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_download_button: true
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  thebe: false

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

sphinx:
  extra_extensions:
    - sphinx_exercise
  local_extensions:
    offline_assets: book/_ext
    parallel_read: book/_ext
    # the equations numbered chapter by chapter, (4.1), (4.2), ... (book/_ext/chapter_equations.py)
    chapter_equations: book/_ext
  config:
    # everything a page loads comes with the book (book/_ext/offline_assets.py)
    mathjax_path: vendor/mathjax/tex-mml-chtml.js
    nb_ipywidgets_js:
      vendor/require.js: {}
      vendor/widgets-paths.js: {}
      vendor/html-manager/embed-amd.js: {}
    bibtex_reference_style: author_year
    suppress_warnings:
      - "mystnb.unknown_mime_type"
    nb_execution_show_tb: true
    nb_merge_streams: true
    nb_render_markdown_format: myst
    html_show_copyright: false
    mathjax3_config:
      tex:
        macros:
          R: "\\mathbb{R}"
