site_name: granshock
site_description: Piston-compression shock experiments in jammed granular packings
docs_dir: docs
site_dir: results/site
strict: true
validation:
  anchors: warn
  unrecognized_links: warn
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
markdown_extensions:
  - admonition
  - pymdownx.details
  - pymdownx.superfences
  - tables
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 2
nav:
  - Home: index.md
  - Physics and methods:
      - The model: model.md
      - Packing: packing.md
      - Shock runs: shock.md
      - Analysis: analysis.md
      - Sweeps: sweeps.md
      - Report: report.md
      - Importing other engines' runs: importing.md
  - Results:
      - Validation: validation.md
      - Performance: performance.md
      - Reproducibility: reproducibility.md
  - Reference:
      - Command line: reference/cli.md
      - Config keys: reference/config.md
      - Summary keys: reference/summary.md
      - Files: reference/files.md
      - Python API: reference/api.md
