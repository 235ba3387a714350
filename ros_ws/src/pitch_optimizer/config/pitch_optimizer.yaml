# Parameters of the pitch_optimizer node (ros2 run pitch_optimizer optimizer_node --ros-args --params-file ...).
pitch_optimizer:
  ros__parameters:
    mesh_intervals: 50      # default collocation intervals of a solve
    max_iterations: 3000    # IPOPT iterations per step (tracking, predictive)
    max_wall_time: 1800.0   # s for both steps together: Case 1 cold at 50 intervals takes 5 to 6 min here
    tolerance: 1.0e-6       # IPOPT tol and constr_viol_tol of step 2 (the predicted pitch)
    tracking_tolerance: 1.0e-2   # IPOPT tol, constr_viol_tol and compl_inf_tol of step 1 (only step 2's guess)
    hessian_approximation: exact                    # IPOPT's Hessian in step 2: exact (CasADi) or limited-memory
    tracking_hessian_approximation: limited-memory  # in step 1: 135 instead of 459 iterations at 50 intervals (README)
    output_root: ""         # empty: $PITCH_OUTPUT_ROOT, else runs/ at the project root
    height: 1.905           # m, the pitcher [Attias et al., Section 2.1]
    body_mass: 97.5         # kg
    reference_file: ""      # a .mot or .csv tracking reference; empty: the built-in fastball
