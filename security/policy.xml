<?xml version="1.0" encoding="UTF-8"?>
<!-- SROS2 access-control policy of the polywear_ros suite (docs/decisions.md D51, README
     "Security"): one enclave per node of launch/demo.launch.yaml and
     launch/bag_roundtrip.launch.yaml, each allowed exactly the topics it publishes and subscribes
     (plus /rosout and /parameter_events, which every rclpy node publishes) and its own parameter
     services; everything else is denied by default. How to deploy it with SROS2 on a full
     ROS 2 install: README, section "Security". The PyPI wheels used here have no DDS security
     plugins, so it is not exercised here; its structure is checked by
     test/test_security_policy.py against the endpoints the nodes create. -->
<policy version="0.2.0">
  <enclaves>
    <!-- bag_replay: replays a bag: the measured blocks and the speed -->
    <enclave path="/polywear/bag_replay">
      <profiles>
        <profile ns="/" node="bag_replay">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/polywear/axlebox/measured</topic>
            <topic>/polywear/vehicle/speed</topic>
            <topic>/rosout</topic>
          </topics>
          <services reply="ALLOW">
            <service>/bag_replay/describe_parameters</service>
            <service>/bag_replay/get_parameter_types</service>
            <service>/bag_replay/get_parameters</service>
            <service>/bag_replay/get_type_description</service>
            <service>/bag_replay/list_parameters</service>
            <service>/bag_replay/set_parameters</service>
            <service>/bag_replay/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- oor_estimator: measured mode: blocks in, OorProfiles out -->
    <enclave path="/polywear/oor_estimator">
      <profiles>
        <profile ns="/" node="oor_estimator">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/polywear/oor/estimated</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/polywear/axlebox/measured</topic>
            <topic>/polywear/vehicle/joint_states</topic>
            <topic>/polywear/vehicle/speed</topic>
          </topics>
          <services reply="ALLOW">
            <service>/oor_estimator/describe_parameters</service>
            <service>/oor_estimator/get_parameter_types</service>
            <service>/oor_estimator/get_parameters</service>
            <service>/oor_estimator/get_type_description</service>
            <service>/oor_estimator/list_parameters</service>
            <service>/oor_estimator/set_parameters</service>
            <service>/oor_estimator/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- monitor: the only node that may publish alerts -->
    <enclave path="/polywear/monitor">
      <profiles>
        <profile ns="/" node="monitor">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/polywear/alerts</topic>
            <topic>/polywear/comparison</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/polywear/axlebox/measured</topic>
            <topic>/polywear/axlebox/simulated</topic>
            <topic>/polywear/oor/estimated</topic>
            <topic>/polywear/vehicle/joint_states</topic>
            <topic>/polywear/vehicle/speed</topic>
          </topics>
          <services reply="ALLOW">
            <service>/monitor/describe_parameters</service>
            <service>/monitor/get_parameter_types</service>
            <service>/monitor/get_parameters</service>
            <service>/monitor/get_type_description</service>
            <service>/monitor/list_parameters</service>
            <service>/monitor/set_parameters</service>
            <service>/monitor/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- vehicle_dynamics: the healthy reference -->
    <enclave path="/polywear/vehicle_dynamics">
      <profiles>
        <profile ns="/" node="vehicle_dynamics">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/polywear/axlebox/simulated</topic>
            <topic>/polywear/contact</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/polywear/oor</topic>
          </topics>
          <services reply="ALLOW">
            <service>/vehicle_dynamics/describe_parameters</service>
            <service>/vehicle_dynamics/get_parameter_types</service>
            <service>/vehicle_dynamics/get_parameters</service>
            <service>/vehicle_dynamics/get_type_description</service>
            <service>/vehicle_dynamics/list_parameters</service>
            <service>/vehicle_dynamics/set_parameters</service>
            <service>/vehicle_dynamics/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
    <!-- bag_record: records what bag_roundtrip.launch.yaml replays -->
    <enclave path="/polywear/bag_record">
      <profiles>
        <profile ns="/" node="bag_record">
          <topics publish="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/parameter_events</topic>
            <topic>/rosout</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/polywear/axlebox/measured</topic>
            <topic>/polywear/vehicle/speed</topic>
          </topics>
          <services reply="ALLOW">
            <service>/bag_record/describe_parameters</service>
            <service>/bag_record/get_parameter_types</service>
            <service>/bag_record/get_parameters</service>
            <service>/bag_record/get_type_description</service>
            <service>/bag_record/list_parameters</service>
            <service>/bag_record/set_parameters</service>
            <service>/bag_record/set_parameters_atomically</service>
          </services>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
