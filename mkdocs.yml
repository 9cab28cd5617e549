# skcontact documentation: `mkdocs build --strict` (CI) or `mkdocs serve` while writing.
# Builds offline: no plugin fetches anything (no inventories, no web fonts, no social cards).
site_name: skcontact
site_description: Tell what a robot arm touched from its joint torques and tracking errors.
docs_dir: docs
site_dir: site
strict: true
# the helper scripts that build the site are not pages
exclude_docs: |
  *.py
  __pycache__/
  snippets/

theme:
  name: material
  font: false            # system fonts: no fetch from a font CDN at view time
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest
  palette:
    - scheme: default
      primary: indigo
      toggle: {icon: material/brightness-7, name: dark mode}
    - scheme: slate
      primary: indigo
      toggle: {icon: material/brightness-4, name: light mode}

# broken links, missing anchors and pages left out of the nav fail the strict build
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc: {permalink: true}
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

# docs/hooks.py: embeds benchmarks/results/, the examples, the CLI's help and included
# files (docs/snippets/, the changelog) into pages
hooks:
  - docs/hooks.py

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            # the networks document skorch parameters they pass on through **kwargs
            docstring_options: {warn_unknown_params: false, warn_missing_types: false}
            docstring_section_style: table
            extensions:
              - docs/griffe_roles.py   # Sphinx roles (:class:`X`) -> cross-links
            filters: ["!^_"]
            heading_level: 2
            inherited_members: false
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: false
            show_source: false
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            signature_crossrefs: false

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - Contact segments and onset: concepts/segments.md
      - Window geometry: concepts/windows.md
      - Voting and decision latency: concepts/voting.md
      - Leakage-free evaluation: concepts/evaluation.md
  - How-to guides:
      - Load the published raw data set: howto/raw-data.md
      - Use your own robot's data: howto/own-data.md
      - Deploy on your robot: howto/deploy-robot.md
      - From a rosbag to a model: howto/rosbag.md
      - Simulate data: howto/simulate.md
      - Pretrain on simulation, fine-tune on real data: howto/sim-to-real.md
      - Tune with Optuna and GridSearchCV: howto/tune.md
      - Compare against sktime baselines: howto/baselines.md
      - Decide within a time budget: howto/decision-time.md
      - Deploy in a real-time loop: howto/realtime.md
      - Run the classifier in a C++ control loop: howto/cpp-runtime.md
      - Export TorchScript and ONNX: howto/export.md
      - Save and load a model: howto/persistence.md
      - Guarantee human recall: howto/recall-guarantee.md
      - Decide early when it is safe: howto/decide-early.md
      - Training progress and the command line: howto/progress.md
  - In depth:
      - The simulator: simulation.md
      - Real time: realtime.md
      - Tuning: tuning.md
      - Baselines: baselines.md
      - Benchmarks: benchmarks.md
      - Reliability: reliability.md
      - Architecture: architecture.md
      - The deployment bundle: bundle-schema.md
  - Benchmark results: results.md
  - Examples gallery: examples.md
  - Command line: cli.md
  - Changelog: changelog.md
  - API reference:
      - Overview: api/index.md
      - Pipeline: api/pipeline.md
      - Presets (what to fit): api/presets.md
      - Networks: api/networks.md
      - Training options: api/training.md
      - Data sets: api/datasets.md
      - Simulation: api/simulation.md
      - Real time and export: api/realtime.md
      - Tuning: api/tuning.md
      - Baselines and sktime: api/baselines.md
      - Evaluation and plots: api/evaluation.md
      - Persistence: api/persistence.md
      - Safety (human-recall guarantee): api/safety.md
      - Decide early (exit cascade): api/cascade.md
      - Testing helpers: api/testing.md
