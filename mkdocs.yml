# Documentation site: `pip install ".[docs]" && mkdocs build --strict` (CI: .ci/run).
# Code blocks marked `exec="on"` are run at build time (markdown-exec), so the pages' code and
# printed numbers come from the installed package.
site_name: topp_human
site_description: Minimum-time walking of a nine-link planar human along a normal gait pattern
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    primary: indigo

nav:
  - Home: index.md
  - Quickstart: quickstart.md
  - Command line: cli.md
  - Tutorials:
      - Reproducing the paper: reproduction.md
      - Ablation study: tutorials/ablation.md
      - Your own gait pattern: tutorials/own-pattern.md
      - Which muscle to train: tutorials/which-muscle.md
      - Population studies: tutorials/population.md
      - "Amputee gait: prosthetic ankles": tutorials/prosthesis.md
  - Background:
      - The step path: step-path.md
      - "Replay: the path at a time law": replay.md
      - "Dynamic consistency: the recorded walk": dynamic-consistency.md
      - Model sensitivity: model-sensitivity.md
      - The six groups: groups.md
      - "Validation: measured walking speeds": validation.md
      - Theory: theory.md
      - Architecture: architecture.md
      - Benchmarks: benchmarks.md
      - Grid convergence: grid-convergence.md
      - Status: status.md
      - "Glossary: the constraint keys": glossary.md
  - API reference:
      - api/index.md
      - Solving: api/solve.md
      - Subject: api/subject.md
      - Gait pattern and step path: api/path.md
      - Constraints: api/constraints.md
      - Figures: api/plots.md
      - Studies: api/studies.md
      - Configuration files: api/config.md
      - Exports: api/export.md
      - Errors: api/errors.md
      - Internals: api/internals.md

# Python files under docs/ are scripts (the figures; griffe_rst.py, a griffe extension of
# this build that turns the docstrings' reStructuredText roles and tables into Markdown).
exclude_docs: |
  *.py

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.tabbed:
      alternate_style: true

plugins:
  - search
  - markdown-exec
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/griffe_rst.py:RestructuredText
            docstring_style: numpy
            docstring_section_style: table
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
