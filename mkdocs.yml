site_name: pathstop
site_description: Path-accurate, jerk-limited online stopping of industrial robots
repo_name: pathstop
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  gen_reference.py
  gen_results.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

markdown_extensions:
  - admonition
  - attr_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_reference.py
        - docs/gen_results.py
  - literate-nav:
      nav_file: SUMMARY.md
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Methods:
      - The methods and their mathematics: methods.md
      - The project's ALI, stage by stage: robust-ali.md
  - Stopping data for safety engineers: stop-maps.md
  - Robots and programs: robots-and-programs.md
  - URDF robots and ROS 2 bags: robots-and-bags.md
  - The stream contract: stream-contract.md
  - Speed override along the path: speed-override.md
  - The paper's experiments: experiments.md
  - Benchmark:
      - Corpus, baselines and benchmark: benchmark.md
      - Benchmark results: benchmark-results.md
      - The physical space: physical-space.md
      - "Results: the physical space": results/space.md
      - "Results: on-path optimum": results/onpath_optimum.md
      - "Results: ablation": results/ablation.md
      - "Results: stop-map benchmark": results/stop_map.md
      - "Results: mutation testing": results/mutation.md
      - "Results: speed override": results/speed.md
      - "Results: cost of a speed-override cycle": results/speed-timing.md
      - "Results: the compiled-core spike": results/core-spike.md
      - "Results: the curve between the samples": results/curve-between-samples.md
  - Guarantees and testing:
      - What is guaranteed and how it is tested: guarantees.md
      - The fuzz sweep: fuzz.md
  - Definitions: definitions.md
  - Architecture: architecture.md
  - FAQ: faq.md
  - Changelog: changelog.md
  - API reference: reference/
