# Parameters of the pitch_optimizer node (ros2 run pitch_optimizer optimizer_node --ros-args --params-file ...).
# The pitcher is the model node's (model_prefix); docs/formulation.md describes the two steps.
pitch_optimizer:
  ros__parameters:
    mesh_intervals: 50      # collocation intervals of a request that gives none
    max_iterations: 3000    # IPOPT iterations per step (tracking, predictive)
    max_wall_time: 1800.0   # s for both steps of a case together
    tolerance: 1.0e-6       # IPOPT tol and constr_viol_tol of step 2 (the predicted pitch)
    tracking_tolerance: 1.0e-2   # IPOPT tol, constr_viol_tol and compl_inf_tol of step 1 (only step 2's guess)
    hessian_approximation: exact                    # IPOPT's Hessian in step 2: exact (CasADi) or limited-memory
    tracking_hessian_approximation: limited-memory  # in step 1: IPOPT's L-BFGS on exact gradients (Moco's default)
    output_root: ""         # empty: $PITCH_OUTPUT_ROOT, else runs/ at the project root
    reference_file: ""      # a .mot or .csv tracking reference or a measured-pitch table; empty: the built-in fastball
    pitch_id: ""            # the pitch of a measured-pitch reference_file (shipped mapping) to track; empty: its only pitch
    reference_roots: [""]   # directories a request's reference_file may lie in (docs/security.md); "": this package's data and $PITCH_DATA
    model_prefix: /pitch_model   # the model node whose get_model gives the pitcher
    service_timeout: 10.0   # s to wait for the model node's get_model
