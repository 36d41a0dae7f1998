format: jb-book
root: book/intro
parts:
  - caption: Getting started
    chapters:
      - file: notebooks/00_introduction
      - file: book/notation
  - caption: The robot
    chapters:
      - file: notebooks/01_delta_robot
      - file: notebooks/02_kinematics
      - file: notebooks/03_dynamics
  - caption: Planning and optimization
    chapters:
      - file: notebooks/04_path_planning
      - file: notebooks/05_trajectory_optimization
      - file: notebooks/06_sppto
  - caption: Looking back
    chapters:
      - file: notebooks/07_summary
  - caption: Reference
    chapters:
      - file: book/glossary
      - file: book/bibliography
