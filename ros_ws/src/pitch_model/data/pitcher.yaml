# The pitcher: every number that defines the multibody model, each with its source.
# Read by pitch_model.core.pitcher_data; nothing else in the code defines the model.
#
# Conventions
# - Segment frames follow OpenSim (the paper's tool): X anterior, Y superior, Z to the right,
#   in the neutral pose (standing upright, arms hanging at the sides, palms facing the thighs).
#   Left-side positions mirror Z; left-side joint axes are mirrored pseudo-vectors (-x, -y, z).
# - The world frame follows ROS REP 103: Z up, +X toward home plate. It is the OpenSim ground
#   frame (Y up, X toward home plate) rotated +90 deg about X, so (x, y, z)_opensim ->
#   (x, -z, y)_world. This is the only place the two frames meet (joint "world_to_ground").
#   Axes the paper names in OpenSim terms keep their meaning in the segment frames: the valgus
#   axis of Appendix C, "-Y in the humerus frame", is -Y of humerus_r (its long axis).
# - Units: m, kg, rad in the code; the tables below state their own units.

references:
  attias: >-
    Attias CE, Uchida TK, Inkol K, McPhee J. Musculoskeletal Modelling and Predictive Simulation
    of Baseball Pitching to Improve Performance and Mitigate Injury Using Forward Dynamics and
    Optimal Control. (shared/reference/pitching-paper.txt), Section 2.1 and Appendix A.
  de_leva: >-
    de Leva P (1996). Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
    J Biomech 29(9):1223-1230, Table 4 (males; reference stature 1741 mm).
  winter: >-
    Winter DA (2009). Biomechanics and Motor Control of Human Movement, 4th ed., Fig. 4.1
    (segment lengths as fractions of body height H, after Drillis and Contini 1966).
  gait2392: >-
    Delp SL et al. (1990) IEEE Trans Biomed Eng 37:757-767, as the OpenSim gait2392 model
    (generic subject 1.80 m): hip_r location in pelvis (-0.0707, -0.0661, 0.0835) m;
    calcn_r in talus (-0.04877, -0.04195, 0.00792) m; mtp_r in calcn (0.1788, -0.002, 0.00108) m.
  rajagopal: >-
    Rajagopal A et al. (2016) IEEE Trans Biomed Eng 63:2068-2079, full-body model (generic
    subject 1.70 m): acromial_r location in torso (0.003155, 0.3715, 0.17) m.
  smooth_contact: >-
    Serrancoli G, Falisse A, Dembia C et al. (2019) IEEE TNSRE 27:1424-1433: the smooth
    Hunt-Crossley law of OpenSim's SmoothSphereHalfSpaceForce; parameter values as in the
    gait models of OpenSim Moco's examples (example2DWalking, after Umberger; Falisse et al. 2019).
  standard_gravity: >-
    3rd Conference Generale des Poids et Mesures (1901): the standard acceleration of gravity
    g_n = 980.665 cm/s^2; ISO 80000-3:2019, standard acceleration of free fall.
  jackson: >-
    Jackson MI (2010). The mechanics of the table contact phase of gymnastics vaulting. PhD thesis,
    Loughborough University: whole-body torque-generator parameters of an elite gymnast from
    isovelocity dynamometry, as tabulated in RBDL's muscle addon (Millard2016TorqueMuscle,
    data set "Gymnast", maxAngularVelocity); the thesis itself was not read here.
  fleisig: >-
    Fleisig GS, Andrews JR, Dillman CJ, Escamilla RF (1995). Kinetics of baseball pitching with
    implications about injury mechanisms. Am J Sports Med 23(2):233-239 (forces in % body weight).

pitcher:
  height: 1.905            # m, 6'3"   [attias, Section 2.1]
  body_mass: 97.5          # kg, 215 lb [attias, Section 2.1]

# Gravity: standard acceleration g_n (m/s^2), along -Z of the world frame [standard_gravity].
# Body weight BW, the unit of ground reactions and support loads, is body_mass x gravity, the
# ball excluded [attias, Figs. E3-E4: "97.5 kg = 956.2 N of BW"; fleisig].
gravity: 9.80665

anthropometry:
  reference_stature: 1.741  # m [de_leva]
  # Ankle joint centre above the sole, fraction of H [winter: 0.039 H].
  ankle_height_ratio: 0.039
  # de Leva Table 4, males. length: mm at the reference stature; mass: % body mass;
  # com: % of the length from the first (proximal/cranial) end point; radii of gyration:
  # % of the length about the sagittal (anterior-posterior), transverse (medio-lateral)
  # and longitudinal axes.
  segments:
    head:        {ends: [VERT, CERV], length: 242.9, mass: 6.94,  com: 50.02, r_sag: 30.3, r_trans: 31.5, r_long: 26.1}
    upper_trunk: {ends: [CERV, XYPH], length: 242.1, mass: 15.96, com: 50.66, r_sag: 50.5, r_trans: 32.0, r_long: 46.5}
    mid_trunk:   {ends: [XYPH, OMPH], length: 215.5, mass: 16.33, com: 45.02, r_sag: 48.2, r_trans: 38.3, r_long: 46.8}
    lower_trunk: {ends: [OMPH, MIDH], length: 145.7, mass: 11.17, com: 61.15, r_sag: 61.5, r_trans: 55.1, r_long: 58.7}
    upper_arm:   {ends: [SJC, EJC],   length: 281.7, mass: 2.71,  com: 57.72, r_sag: 28.5, r_trans: 26.9, r_long: 15.8}
    forearm:     {ends: [EJC, WJC],   length: 268.9, mass: 1.62,  com: 45.74, r_sag: 27.6, r_trans: 26.5, r_long: 12.1}
    hand:        {ends: [WJC, MET3],  length: 86.2,  mass: 0.61,  com: 79.00, r_sag: 62.8, r_trans: 51.3, r_long: 40.1}
    thigh:       {ends: [HJC, KJC],   length: 422.2, mass: 14.16, com: 40.95, r_sag: 32.9, r_trans: 32.9, r_long: 14.9}
    shank:       {ends: [KJC, LMAL],  length: 434.0, mass: 4.33,  com: 44.59, r_sag: 25.5, r_trans: 24.9, r_long: 10.3}
    foot:        {ends: [HEEL, TTIP], length: 258.1, mass: 1.37,  com: 44.15, r_sag: 25.7, r_trans: 24.5, r_long: 12.4}
  # Offsets that de Leva does not give, as fractions of the source model's subject height,
  # so that they scale with H like the segment lengths.
  hip_half_width_ratio: 0.046389      # 0.0835 m / 1.80 m   [gait2392 hip_r z]
  shoulder_half_width_ratio: 0.1      # 0.17 m / 1.70 m     [rajagopal acromial_r z]
  # Shoulder joint centre below CERV: the suprasternale level, i.e. the difference of de Leva's
  # two trunk definitions CERV-MIDH (603.3 mm) and SUPR-MIDH (531.9 mm), mm at the reference stature.
  shoulder_below_cerv: 71.4           # [de_leva]
  # Foot: heel behind the ankle joint and metatarsal heads ahead of it, as fractions of the foot
  # length (gait2392: heel 0.04877 m behind, mtp 0.1788 - 0.04877 = 0.1300 m ahead, foot 0.26 m).
  heel_behind_ankle_ratio: 0.1876     # 0.04877 / 0.26   [gait2392]
  mtp_ahead_of_ankle_ratio: 0.5000    # 0.1300 / 0.26    [gait2392]
  # Base of the 2nd metacarpal on the hand, from the wrist centre: fraction of hand length
  # distally and radially (toward the thumb, +X in the neutral pose). Our estimate of the
  # carpometacarpal joint from hand anatomy; the paper gives no coordinates.
  mc2_base_distal_ratio: 0.25
  mc2_base_radial_ratio: 0.20

baseball:                  # [attias, Section 2.1]: solid sphere fixed to the right hand
  mass: 0.145              # kg
  radius: 0.0364           # m
  inertia: 7.68e-5         # kg m^2, each principal moment
  # Fastball grip: the ball centre sits one radius palmar (-Z of the right hand in the
  # neutral pose) from the base of the 2nd metacarpal.

contact:
  # Lead (left) foot spheres [attias, Section 2.1: radii]; the ball of the foot is taken at the
  # metatarsal heads. Force parameters [smooth_contact] (Moco 2D gait model values).
  lead_heel_radius: 0.03     # m
  lead_toe_radius: 0.015     # m
  stiffness: 3067776.0       # N/m
  dissipation: 2.0           # s/m
  static_friction: 0.8
  dynamic_friction: 0.8
  viscous_friction: 0.5      # s/m
  transition_velocity: 0.2   # m/s
  constant_contact_force: 1.0e-5  # N
  hertz_smoothing: 300.0     # 1/m
  hunt_crossley_smoothing: 50.0   # s/m
  # A foot is on the ground when its vertical ground reaction (spheres together) is at least
  # this share of body weight. Project choice: the smooth contact law never reaches exactly
  # zero; 2 % BW is about 19 N at 97.5 kg, the order of the 10-20 N thresholds used on force
  # plates. The analysis uses it for "lead foot in the air", the OCP for "planted at release".
  ground_contact_threshold_bw: 0.02
  # The regulation mound, for the formulations that stand on it (the paper ignores it: flat
  # ground [attias, Section 2.1]). The slope starts 6 in in front of the pitcher's plate and
  # falls 1 in per ft (atan(1/12) = 4.76 deg) toward home plate (MLB rules as secondary pages
  # give them: baseballrulesacademy.com Rule 2.04, ballfields.com; shared/design/
  # well-posed-notes.md). The rear-foot point stands at the plate's front edge, so the slope
  # starts mound_slope_ahead in front of it.
  mound_slope: 4.76          # deg
  mound_slope_ahead: 0.152   # m, in +X from the rear-foot anchor
  # Rear (right) foot: a point constraint between the plantar point under the distal end of the
  # 3rd metatarsal and a fixed ground point [attias, Section 2.1, Appendix D].

# The 34 degrees of freedom [attias, Appendix A], in its order and with its bounds (deg, or m
# for the pelvis translations), actuator peak torques (N m; N for translations) and initial
# pose at peak lead-knee height. axis: joint axis in the parent segment frame (OpenSim
# convention, see above), signed so that the positive direction is the table's (+) wording.
# The Appendix A labels are kept verbatim as labels; where a label's sign wording does not
# match its physical direction under the initial pose, the initial pose and bounds govern.
coordinates:
  - {name: pelvis_tilt,       label: "Pelvis Ipsilateral(+)/Contralateral(-) Tilt",         lower: -75,  upper: 75,  peak: 600, axis: [0, 0, 1], initial: -11.1}
  - {name: pelvis_rotation,   label: "Pelvis Clockwise(+)/Counterclockwise(-) Rotation",    lower: -90,  upper: 90,  peak: 600, axis: [0, 1, 0], initial: -90.0}
  - {name: pelvis_list,       label: "Pelvis Posterior(+)/Anterior(-) Tilt",                lower: -90,  upper: 90,  peak: 600, axis: [-1, 0, 0], initial: -6.6}
  - {name: pelvis_tx,         label: "Pelvis Posterior(+)/Anterior(-) Translation",         lower: 0.0,  upper: 1.1, peak: 650, axis: [1, 0, 0], initial: 0.0}
  - {name: pelvis_ty,         label: "Pelvis Superior(+)/Inferior(-) Translation",          lower: 0.5,  upper: 1.5, peak: 650, axis: [0, 1, 0], initial: 1.0}
  - {name: pelvis_tz,         label: "Pelvis Ipsilateral(+)/Contralateral(-) Translation",  lower: -0.3, upper: 0.3, peak: 650, axis: [0, 0, 1], initial: 0.0}
  - {name: lumbar_bending,    label: "Lumbar Ipsilateral(+)/Contralateral(-) Tilt",         lower: -75,  upper: 75,  peak: 500, axis: [1, 0, 0], initial: -15}
  - {name: lumbar_rotation,   label: "Lumbar Clockwise(+)/Counterclockwise(-) Rotation",    lower: -90,  upper: 90,  peak: 500, axis: [0, 1, 0], initial: 20}
  - {name: lumbar_extension,  label: "Lumbar Posterior(+)/Anterior(-) Flexion",             lower: -90,  upper: 40,  peak: 500, axis: [0, 0, 1], initial: 10}
  - {name: hip_flexion_r,     label: "Right Hip Flexion(+)/Extension(-)",                   lower: -45,  upper: 120, peak: 750, axis: [0, 0, 1], initial: 28}
  - {name: hip_adduction_r,   label: "Right Hip Adduction(+)/Abduction(-)",                 lower: -60,  upper: 40,  peak: 750, axis: [1, 0, 0], initial: 4}
  - {name: hip_rotation_r,    label: "Right Hip Internal(+)/External(-) Rotation",          lower: -90,  upper: 90,  peak: 750, axis: [0, 1, 0], initial: 14}
  - {name: knee_angle_r,      label: "Right Knee Extension(+)/Flexion(-)",                  lower: -130, upper: 10,  peak: 500, axis: [0, 0, 1], initial: -30}
  - {name: ankle_angle_r,     label: "Right Ankle Dorsiflexion(+)/Plantar Flexion(-)",      lower: -75,  upper: 75,  peak: 175, axis: [0, 0, 1], initial: 20}
  - {name: subtalar_angle_r,  label: "Right Ankle Inversion(+)/Eversion(-)",                lower: -50,  upper: 50,  peak: 150, axis: [1, 0, 0], initial: 0.6}
  - {name: hip_flexion_l,     label: "Left Hip Flexion(+)/Extension(-)",                    lower: -45,  upper: 120, peak: 750, axis: [0, 0, 1], initial: 120}
  - {name: hip_adduction_l,   label: "Left Hip Adduction(+)/Abduction(-)",                  lower: -60,  upper: 40,  peak: 750, axis: [-1, 0, 0], initial: 10}
  - {name: hip_rotation_l,    label: "Left Hip Internal(+)/External(-) Rotation",           lower: -90,  upper: 90,  peak: 750, axis: [0, -1, 0], initial: 0}
  - {name: knee_angle_l,      label: "Left Knee Extension(+)/Flexion(-)",                   lower: -130, upper: 10,  peak: 500, axis: [0, 0, 1], initial: -120}
  - {name: ankle_angle_l,     label: "Left Ankle Dorsiflexion(+)/Plantar Flexion(-)",       lower: -75,  upper: 75,  peak: 175, axis: [0, 0, 1], initial: 0}
  - {name: shoulder_flexion_r,   label: "Right Shoulder Horizontal Flexion(+)/Extension(-)", lower: -40, upper: 90,  peak: 450, axis: [0, 1, 0], initial: 40}
  - {name: shoulder_abduction_r, label: "Right Shoulder Abduction(+)/Adduction(-)",         lower: 0,    upper: 180, peak: 450, axis: [-1, 0, 0], initial: 20}
  - {name: shoulder_rotation_r,  label: "Right Shoulder Internal(+)/External(-) Rotation",  lower: -180, upper: 20,  peak: 450, axis: [0, 1, 0], initial: 10}
  - {name: elbow_flexion_r,   label: "Right Elbow Flexion(+)/Extension(-)",                 lower: 0,    upper: 130, peak: 350, axis: [0, 0, 1], initial: 120}
  - {name: pro_sup_r,         label: "Right Forearm Pronation(+)/Supination(-)",            lower: -90,  upper: 90,  peak: 350, axis: [0, 1, 0], initial: 90}
  - {name: wrist_deviation_r, label: "Right Wrist Ulnar(+)/Radial(-) Deviation",            lower: -10,  upper: 10,  peak: 120, axis: [0, 0, -1], initial: 0}
  - {name: wrist_flexion_r,   label: "Right Wrist Flexion(+)/Extension(-)",                 lower: -70,  upper: 70,  peak: 300, axis: [1, 0, 0], initial: 10}
  - {name: shoulder_flexion_l,   label: "Left Shoulder Horizontal Flexion(+)/Extension(-)", lower: -40,  upper: 90,  peak: 450, axis: [0, -1, 0], initial: 10}
  - {name: shoulder_abduction_l, label: "Left Shoulder Abduction(+)/Adduction(-)",          lower: 0,    upper: 180, peak: 450, axis: [1, 0, 0], initial: 10}
  - {name: shoulder_rotation_l,  label: "Left Shoulder Internal(+)/External(-) Rotation",   lower: -180, upper: 20,  peak: 450, axis: [0, -1, 0], initial: 10}
  - {name: elbow_flexion_l,   label: "Left Elbow Flexion(+)/Extension(-)",                  lower: 0,    upper: 130, peak: 350, axis: [0, 0, 1], initial: 105}
  - {name: pro_sup_l,         label: "Left Forearm Pronation(+)/Supination(-)",             lower: -90,  upper: 90,  peak: 350, axis: [0, -1, 0], initial: 0}
  # Appendix A gives the left wrist 300 N m for deviation and 120 N m for flexion, the reverse
  # of the right wrist (120 and 300); kept as printed.
  - {name: wrist_deviation_l, label: "Left Wrist Ulnar(+)/Radial(-) Deviation",             lower: -10,  upper: 10,  peak: 300, axis: [0, 0, -1], initial: 0}
  - {name: wrist_flexion_l,   label: "Left Wrist Flexion(+)/Extension(-)",                  lower: -70,  upper: 70,  peak: 120, axis: [-1, 0, 0], initial: 0}

# The kinematic tree: each joint carries its coordinates in order (one Pinocchio joint each,
# chained through massless intermediate frames) from a landmark of the parent segment.
# Prismatic pelvis translations come first so they move along the ground axes (as OpenSim's
# gait models do); the rotation sequence then follows gait2392 (tilt, list, rotation).
joints:
  - {name: ground_pelvis, parent: ground,    child: pelvis,    at: ground,     coordinates: [pelvis_tx, pelvis_ty, pelvis_tz, pelvis_tilt, pelvis_list, pelvis_rotation]}
  - {name: lumbar,        parent: pelvis,    child: torso,     at: lumbar,     coordinates: [lumbar_extension, lumbar_bending, lumbar_rotation]}
  - {name: hip_r,         parent: pelvis,    child: femur_r,   at: hip_r,      coordinates: [hip_flexion_r, hip_adduction_r, hip_rotation_r]}
  - {name: knee_r,        parent: femur_r,   child: tibia_r,   at: knee_r,     coordinates: [knee_angle_r]}
  - {name: ankle_r,       parent: tibia_r,   child: foot_r,    at: ankle_r,    coordinates: [ankle_angle_r, subtalar_angle_r]}
  - {name: hip_l,         parent: pelvis,    child: femur_l,   at: hip_l,      coordinates: [hip_flexion_l, hip_adduction_l, hip_rotation_l]}
  - {name: knee_l,        parent: femur_l,   child: tibia_l,   at: knee_l,     coordinates: [knee_angle_l]}
  - {name: ankle_l,       parent: tibia_l,   child: foot_l,    at: ankle_l,    coordinates: [ankle_angle_l]}
  - {name: shoulder_r,    parent: torso,     child: humerus_r, at: shoulder_r, coordinates: [shoulder_flexion_r, shoulder_abduction_r, shoulder_rotation_r]}
  - {name: elbow_r,       parent: humerus_r, child: ulna_r,    at: elbow_r,    coordinates: [elbow_flexion_r]}
  - {name: radioulnar_r,  parent: ulna_r,    child: radius_r,  at: origin,     coordinates: [pro_sup_r]}
  - {name: wrist_r,       parent: radius_r,  child: hand_r,    at: wrist_r,    coordinates: [wrist_deviation_r, wrist_flexion_r]}
  - {name: shoulder_l,    parent: torso,     child: humerus_l, at: shoulder_l, coordinates: [shoulder_flexion_l, shoulder_abduction_l, shoulder_rotation_l]}
  - {name: elbow_l,       parent: humerus_l, child: ulna_l,    at: elbow_l,    coordinates: [elbow_flexion_l]}
  - {name: radioulnar_l,  parent: ulna_l,    child: radius_l,  at: origin,     coordinates: [pro_sup_l]}
  - {name: wrist_l,       parent: radius_l,  child: hand_l,    at: wrist_l,    coordinates: [wrist_deviation_l, wrist_flexion_l]}

# Actuators [attias, Section 2.1 and Appendix A]: one per coordinate, control in [-1, 1] times the
# coordinate's peak torque. On the throwing arm's 7 coordinates (those with muscles) they are
# reserve actuators that supplement the muscles; on the other 27, primary actuators.
reserve_coordinates: [shoulder_flexion_r, shoulder_abduction_r, shoulder_rotation_r, elbow_flexion_r, pro_sup_r, wrist_deviation_r, wrist_flexion_r]

# Elbow loads [attias, Section 2.3, Eq. (2)]: the osseous articulation moment arm d_Art, "found
# to be 18.6 mm" in the paper's scaled 1.905 m model. For another pitcher it scales with the
# segment lengths, i.e. with height: d_Art = 0.0186 m x height / 1.905 m.
elbow:
  articulation_moment_arm: 0.0186      # m, at reference_height [attias]
  reference_height: 1.905              # m [attias]
  # F_JC's direction (the radius long axis, made orthogonal to the valgus axis) is normalized
  # smoothly, p / sqrt(|p|^2 + eps^2), so that it stays differentiable at full extension.
  direction_smoothing: 1.0e-3

# Torque-velocity capacity (beyond the paper; read by the well-posed formulation's torque_velocity
# term): the joint speed (rad/s) at which an actuator's concentric torque capacity falls to zero,
# for both sides, each the mean of the joint's two directions in [jackson] (in parentheses).
# Coordinates without an entry have none: [jackson] gives no value for the pelvis residuals, hip
# ad/abduction and rotation, subtalar, lumbar bending and rotation; its lumbar values were changed
# by the table's authors from the thesis's (1.05 and 0.52 rad/s), so the lumbar extension has none.
torque_velocity:
  max_speed:
    hip_flexion: 9.10          # extension 9.02, flexion 9.18
    knee_angle: 17.92          # extension 19.22, flexion 16.63
    ankle_angle: 14.52         # plantar flexion 11.76, dorsiflexion 17.27
    shoulder_flexion: 18.03    # horizontal adduction 18.05, abduction 18.00
    shoulder_abduction: 17.66  # flexion 19.08, extension 16.25 (the arm's elevation)
    shoulder_rotation: 18.74   # internal 19.47, external 18.00
    elbow_flexion: 18.28       # flexion 18.10, extension 18.45
    pro_sup: 31.67             # supination 35.45, pronation 27.88
    wrist_flexion: 36.47       # extension 36.55, flexion 36.39
    wrist_deviation: 19.90     # radial 21.77, ulnar 18.02
