# The docs site: `mkdocs build --strict` (part of `make test`), `mkdocs serve` to browse.
# No `nav`: every page in docs/ is on the site, in file-name order after index.md.
site_name: swarm_decision_env
site_description: A PettingZoo environment of robot swarms deciding under congestion
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            extensions:
              - mkdocs_griffe.py:PackageDirs
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
