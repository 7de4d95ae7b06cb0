site_name: icropt
site_description: Exact, certified optimal independent contact regions for two-finger force-closure grasps of polygons
docs_dir: docs
site_dir: site
strict: true

# not pages: the scripts that draw the pictures, the griffe extension of the
# API reference, the mkdocs hook, and the command-line transcripts that
# gallery.py writes (pulled into pages by pymdownx.snippets). docs/schemas/ (a link
# to the package's icropt/schemas/)
# is copied into the site as it is, so the JSON Schemas are published with it.
exclude_docs: |
  gallery.py
  gripper_pages.py
  three_finger_pages.py
  griffe_rst.py
  hooks.py
  snippets/
  __pycache__/

# repo_url, repo_name and the version in the footer come from the installed
# package's metadata (pyproject.toml), set by this hook
hooks:
  - docs/hooks.py

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Inputs: inputs.md
  - Algorithms: algorithms.md
  - Architecture: architecture.md
  - Certificates & tolerances: certificates.md
  - How it is tested: testing.md
  - The real gripper: gripper.md
  - Three fingers: three-finger.md
  - CLI reference: cli.md
  - Batch and clusters: batch.md
  - API reference: api.md
  - Benchmarks: benchmarks.md
  - Where the time goes: performance.md
  - Gallery: gallery.md

theme:
  name: material
  icon:
    repo: fontawesome/brands/github
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow
  palette:
    - scheme: default
      primary: blue grey
      accent: red

validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.snippets:
      base_path: [docs]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            docstring_section_style: table
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            heading_level: 3
            extensions:
              - docs/griffe_rst.py
