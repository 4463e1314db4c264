# The documentation site: `make docs` builds it into site/ (not committed), warnings as errors.
# The Reference pages are generated from the code on every build (scripts/mkdocs_hooks.py).
site_name: ETHD control stack
site_description: ROS 2 Jazzy control stack for encounter-type haptic displays (Gonzalez, Bachta & Gosselin, ICRA 2015)
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
theme:
  name: material
  font: false            # no web fonts fetched: the site reads offline
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight
plugins:
  - search
extra_css:
  - stylesheets/extra.css
hooks:
  - scripts/mkdocs_hooks.py
markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started:
      - getting-started/index.md
      - Install (pip-only): getting-started/install.md
      - On a ROS 2 Jazzy install: getting-started/ros-install.md
      - First run: getting-started/first-run.md
      - A real device (CANopen, ros2_control): real-device.md
  - Tutorials:
      - tutorials/index.md
      - Reproduce Figs 9-12: tutorials/reproduce-paper.md
      - Push on the wall live: tutorials/push-on-the-wall.md
      - Write a new control law: tutorials/new-control-law.md
      - Add a scene shape: tutorials/new-scene-shape.md
      - Run a sweep: tutorials/sweep.md
      - Record, replay and re-run a bag: tutorials/bags.md
  - Concepts:
      - concepts/index.md
      - The paper's model and conventions: concepts/model.md
      - The two laws: concepts/laws.md
      - The estimator: concepts/estimator.md
      - Timing (lockstep, real time): concepts/timing.md
      - Profiles: concepts/profiles.md
      - Safety: concepts/safety.md
      - Contact in 2-D: concepts/contact2d.md
  - Reference:
      - reference/index.md
      - Executables: reference/executables.md
      - Nodes and parameters: reference/nodes.md
      - Topics and QoS: reference/topics.md
      - Messages: reference/messages.md
      - The ethd command: reference/cli.md
      - Scenario keys: reference/scenario.md
      - Profiles: reference/profiles.md
      - Registries: reference/registries.md
  - Results:
      - results/index.md
      - Paper metrics: results/metrics.md
      - Sweeps: results/sweeps.md
      - Real time: results/realtime.md
      - Fault soak: results/fault-soak.md
  - Known limits: limits.md
  - Contributing: contributing.md
