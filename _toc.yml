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
        sections:
          - file: notebooks/01_1_structure_and_parameters
          - file: notebooks/01_2_model_and_poses
      - file: notebooks/02_kinematics
        sections:
          - file: notebooks/02_1_inverse_and_forward_kinematics
          - file: notebooks/02_2_jacobian_and_singularities
          - file: notebooks/02_3_workspace_and_conditioning
      - file: notebooks/03_dynamics
        sections:
          - file: notebooks/03_1_virtual_work_and_lagrangian
          - file: notebooks/03_2_using_the_model
          - file: notebooks/03_3_physics_engine
  - caption: Planning and optimization
    chapters:
      - file: notebooks/04_path_planning
        sections:
          - file: notebooks/04_1_planning_problem
          - file: notebooks/04_2_roadmap
          - file: notebooks/04_3_genetic_algorithm
          - file: notebooks/04_4_comparison
          - file: notebooks/04_5_constraints_and_robot
          - file: notebooks/04_6_trees_and_configuration_space
          - file: notebooks/04_7_rrt_star
      - file: notebooks/05_trajectory_optimization
        sections:
          - file: notebooks/05_1_path_dynamics
          - file: notebooks/05_2_phase_plane
          - file: notebooks/05_3_dynamic_programming
          - file: notebooks/05_4_dmoc
          - file: notebooks/05_5_dmoc_on_a_path
          - file: notebooks/05_6_comparing_the_methods
          - file: notebooks/05_7_convex_view
          - file: notebooks/05_8_between_the_nodes
      - file: notebooks/06_sppto
        sections:
          - file: notebooks/06_1_one_problem
          - file: notebooks/06_2_examples
          - file: notebooks/06_3_yardstick
          - file: notebooks/06_4_refinement
          - file: notebooks/06_5_weights
      - file: notebooks/07_following
        sections:
          - file: notebooks/07_1_tracking
          - file: notebooks/07_2_margins
          - file: notebooks/07_3_planning_with_the_full_model
  - caption: Looking back
    chapters:
      - file: notebooks/08_summary
  - caption: Appendix
    chapters:
      - file: notebooks/A0_reproducing_the_thesis
        sections:
          - file: notebooks/A1_robot_and_dynamics
          - file: notebooks/A2_path_planning
          - file: notebooks/A3a_trajectory_dp
          - file: notebooks/A3b_trajectory_tables
          - file: notebooks/A4_sppto
  - caption: Reference
    chapters:
      - file: book/package
      - file: book/glossary
      - file: book/lecturers
      - file: book/bibliography
