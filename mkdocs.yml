site_name: handctrl
site_description: Stable multi-finger grasps, from the paper to the control loop.
docs_dir: docs
strict: true
exclude_docs: |
  griffe_rst.py
theme:
  name: readthedocs
  navigation_depth: 3
  highlightjs: false  # no CDN: the site works offline
markdown_extensions:
  - tables
  - admonition
  - fenced_code
  - toc:
      permalink: true
validation:
  links:
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Scenario files: scenario-format.md
  - The paper in code: equations.md
  - Examples: examples.md
  - Design notes: design.md
  - Planning datasets: batch.md
  - API reference:
      - Theory: api/theory.md
      - Planning: api/planning.md
      - Gains: api/gains.md
      - Shapes: api/shapes.md
      - Hands: api/hand.md
      - Control: api/control.md
      - Simulation: api/sim.md
      - MuJoCo: api/mujoco.md
      - Viewer: api/viewer.md
      - Scenarios: api/scenario.md
      - Figures: api/figures.md
      - Errors: api/errors.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/griffe_rst.py:RestToMarkdown
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            heading_level: 2
