# Jupyter Book 1 configuration of the SAM reproducibility report.
# Notebooks are executed by papermill (python -m sam book build), never by the book.
# Build: jupyter-book build . -W --keep-going (from a clean _build; make book does it).
title: "The swinging Atwood's machine: a reproducibility report"
author: The SAM team
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv/**
  - _build
  - _build/**
  - tests
  - tests/**
  - notebooks
  - notebooks/**
  - node_modules
  - node_modules/**
  - benchmarks
  - sam
  - "**.ipynb_checkpoints"
  - ".*"
  - "**/.*"
  - out
  - "out*"
  - README.md

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - colon_fence
    - dollarmath
    - amsmath
    - substitution

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""

repository:
  url: ""

latex:
  latex_documents:
    targetname: book.tex

sphinx:
  config:
    # Jupyter Book's default extensions minus sphinx_thebe (its pages embed a
    # thebe URL on a CDN) and sphinx.ext.intersphinx (would fetch inventories
    # at build time): nothing is fetched or loaded remotely. (sphinx_comments
    # stays: Jupyter Book always sets its config; disabled, it adds nothing.)
    # Jupyter Book appends sphinx_jupyterbook_latex and sphinx_multitoc_numbering.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_external_toc
      - sphinx_design
      - sphinx_comments
      - sphinx_book_theme
      # the book's own: a number held to its unit, a percentage one way, on every page (sam/book/build/typography.py)
      - sam.book.build.typography
    # Markdown outputs of the notebooks (tables) are parsed as MyST, not CommonMark.
    nb_render_markdown_format: myst
    # Everything the pages load is served from _static (no CDN): see
    # sam/bookbuild.py (vendor_assets) and package.json.
    html_static_path: [book/_static]
    mathjax_path: vendor/mathjax/tex-chtml.js
    html_css_files: [sam.css, sam-explorer.css, sam-reader.css, sam-fit.css, sam-print.css]
    # the static explorer (book/_static/sam-explorer.js): the paper's RK4 in the browser;
    # it does nothing on a page without its markup
    html_js_files: [sam-explorer.js, sam-reader.js]
    nb_ipywidgets_js:
      vendor/require.min.js: {}
      # maps the widget modules' names to _static/vendor/html-manager/ (their fonts)
      sam-widgets-base.js: {}
      vendor/html-manager/embed-amd.js:
        # third-party widget modules would be fetched from this base: a local
        # path, so offline they fail instead of reaching a CDN
        data-jupyter-widgets-cdn: ./offline-no-remote/
    html_theme_options:
      # the landing page (the book's findings) first in every page's navigation; html: home_page_in_navbar above
      # sets it, but these options replace what Jupyter Book derives from it
      home_page_in_toc: true
      search_bar_text: Search this book...
      use_download_button: true
      use_fullscreen_button: true
      use_repository_button: false
    nb_merge_streams: true
    suppress_warnings: ["myst.domains"]
