site_name: omnikin
site_description: Kinematics, control and simulation of omnidirectional wheeled robots
docs_dir: docs
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
markdown_extensions:
  - admonition
  - tables
  - toc: {permalink: true}
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Reproduce the paper: reproduction-report.md
      - My robot's limits: limits.md
      - Drive a path with real limits: real-robot.md
      - Sensors, slip and the EKF: estimation.md
      - Studies on Dask: studies.md
      - The robot designer: web.md
      - Your robot's logs: real-data.md
  - Guide:
      - Conventions: conventions.md
      - Robot and scenario files: robot-files.md
      - Controllers: controllers.md
      - Figures and notebooks: figures.md
      - ROS, WPILib and Foxglove: interop.md
      - URDF and xacro import: xacro.md
      - Physics (MuJoCo): physics.md
      - On the robot (C, control loops): on-robot.md
      - Hostile input: hardening.md
      - Errata of the paper: errata.md
      - Performance: performance.md
      - Architecture: architecture.md
      - Development: development.md
  - API reference:
      - omnikin: api/index.md
      - kinematics: api/kinematics.md
      - control: api/control.md
      - targets: api/targets.md
      - planning: api/planning.md
      - simulation: api/simulation.md
      - sensing: api/sensing.md
      - physics: api/physics.md
      - formats: api/formats.md
      - interop: api/interop.md
      - figures: api/figures.md
      - paper: api/paper.md
      - study: api/study.md
      - calibration: api/calibration.md
  - Changelog: changelog.md
