# Constants of the analysis of a solved pitch (pitch_analysis.core.analysis), with their sources.

# Throw progress: 0 % at the start of the motion and 100 % at ball release. The paper's
# simulations start at peak lead-knee height and end at release [attias, Section 2.2]; its
# figures label that same span "0 % = initiation of arm-cocking, 100 % = ball release"
# [attias, Figs. 3, 4, E3, F5]. Our OCP ends at release (the ball-speed target binds at the
# final time), so the rule is linear in time over the whole solved motion, for every case.
throw_progress_start: motion_start

# Reserve actuators "are expected to remain small (less than 10 % of the peak joint torque)"
# [attias, Appendix F / Section 3.3, after Hicks et al. 2015, J Biomech Eng 137:020905].
reserve_excursion_percent: 10.0

# A solved pitch is no motion of the model where its last interval, played forward through the
# model's continuous dynamics, throws the ball at a speed this share or more away from the
# solution's own release speed (the record's played_ball_speed). Project choice: open loop, a
# played motion drifts; measured 2026-12-23, Case 1 at 50 intervals 0.007 (41.3 against 41.6
# m/s), at 20 intervals 0.64 (15.0 against 41.6 m/s; docs/formulation.md).
motion_check_share: 0.1

# Lead foot "in the air": its vertical ground reaction below the model's
# ground_contact_threshold_bw (pitch_model's pitcher.yaml, contact), in the model's body weight
# (pitcher.yaml, gravity); both shared with the optimizer's release condition.

# Foot plant of a trajectory without ground forces (a measured pitch: kinematics only): the first
# sample at which a lead-foot contact sphere (pitcher.yaml, contact: lead heel and toe) comes
# within this height (m) of the ground plane z = 0, its centre height minus its radius. Project
# choice: a numerical tolerance for an inverse-kinematics solution that holds the planted foot's
# spheres on the ground (the default reference motion's, pitch_optimizer: within about 1 mm once
# planted); its lead foot, landing at about 0.25 m/s, crosses 1 mm in 4 ms. With ground forces,
# foot plant is the lead foot carrying the contact threshold (above).
foot_plant_contact_height: 0.001
