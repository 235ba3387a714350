<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 access control of pitch-sim's nodes (docs/security.md): each enclave may use only the
     project's topics and services, and what every rclpy node needs (/rosout, parameters, its
     type-description service). `ros2 security create_permission KEYSTORE ENCLAVE this-file`
     signs one enclave's permissions; tests/test_security_policy.py checks it against the topics
     and services the running nodes create. -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/pitch_sim/pitch_model">
      <profiles>
        <profile ns="/" node="pitch_model">
          <topics publish="ALLOW"><topic>/rosout</topic><topic>/parameter_events</topic></topics>
          <topics subscribe="ALLOW"><topic>/parameter_events</topic></topics>
          <services reply="ALLOW">
            <service>~/get_model</service>
            <service>~/forward_kinematics</service>
            <service>~/inverse_dynamics</service>
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/pitch_sim/pitch_optimizer">
      <profiles>
        <profile ns="/" node="pitch_optimizer">
          <topics publish="ALLOW">
            <topic>/pitch/trajectory</topic>
            <topic>/pitch/solve_progress</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW"><topic>/parameter_events</topic></topics>
          <services reply="ALLOW">
            <service>/solve_case</service>
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
          <services request="ALLOW"><service>/pitch_model/get_model</service></services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/pitch_sim/pitch_analysis">
      <profiles>
        <profile ns="/" node="pitch_analysis">
          <topics publish="ALLOW">
            <topic>/pitch/ucl_load</topic>
            <topic>/rosout</topic>
            <topic>/parameter_events</topic>
          </topics>
          <topics subscribe="ALLOW"><topic>/pitch/trajectory</topic><topic>/parameter_events</topic></topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
          <services request="ALLOW">
            <service>/pitch_model/get_model</service>
            <service>/pitch_model/forward_kinematics</service>
            <service>/pitch_model/inverse_dynamics</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/pitch_sim/pitch_solve_client">
      <profiles>
        <profile ns="/" node="pitch_solve_client">
          <topics publish="ALLOW"><topic>/rosout</topic><topic>/parameter_events</topic></topics>
          <topics subscribe="ALLOW">
            <topic>/pitch/solve_progress</topic>
            <topic>/pitch/ucl_load</topic>
            <topic>/parameter_events</topic>
          </topics>
          <services reply="ALLOW">
            <service>~/describe_parameters</service>
            <service>~/get_parameter_types</service>
            <service>~/get_parameters</service>
            <service>~/list_parameters</service>
            <service>~/set_parameters</service>
            <service>~/set_parameters_atomically</service>
            <service>~/get_type_description</service>
          </services>
          <services request="ALLOW">
            <service>/solve_case</service>
            <service>/pitch_model/get_model</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
