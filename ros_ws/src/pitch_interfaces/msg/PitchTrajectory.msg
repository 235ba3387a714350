# A solved pitch, published on /pitch/trajectory (reliable, transient local).
# Names, shapes, units and frames: docs/trajectory-record.md.
# Matrices are row-major float64 arrays [n_samples x n_columns]; the column names are given.
# Coordinates follow Appendix A of Attias et al. in order and sign; angles in rad, lengths in m.
# World frame: REP 103, Z up, +X toward home plate.
std_msgs/Header header
string run_id
bool converged               # false: NOT a valid pitch (solver did not converge)
string solver_status
float64 objective
uint32 iterations
float64 wall_time            # s
float64 played_ball_speed    # m/s: the ball at release when the last interval's controls are played
                             # forward through the model's dynamics; far from ball_velocity's: no
                             # motion of the model. NaN: not played (measured or imported motion)
string request_yaml          # the SolveCase request that produced it, as YAML
string case_yaml             # the resolved case solved (CaseSpec fields and reference), as YAML
PitcherIdentity pitcher      # the pitcher it was solved for

# time, q (positions), v (velocities), a (accelerations), effort (actuator torques, N m or N)
trajectory_msgs/JointTrajectory joints

string[] actuator_names
float64[] actuator_controls  # [n x n_actuators], in [-1, 1]
string[] muscle_names
float64[] excitations        # [n x n_muscles], in [0, 1]
float64[] activations        # [n x n_muscles], in [0, 1]
float64[] muscle_forces      # [n x n_muscles], N

string[] contact_names       # e.g. lead_heel, lead_toe, rear_foot
float64[] contact_forces     # [n x n_contacts x 3], N, world frame

float64[] ball_position      # [n x 3], m, world frame
float64[] ball_velocity      # [n x 3], m/s, world frame
