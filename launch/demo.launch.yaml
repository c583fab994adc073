# The demo suite (`make demo` / `polywear demo` start it): the demo bag replayed into
# oor_estimator (measured mode) -> monitor, with vehicle_dynamics simulating the healthy
# reference for the monitor's comparison.
#   full ROS 2 Jazzy install: ros2 launch polywear_ros demo.launch.yaml [bag:=...] [rate:=...]
#   here (no launch package):  polywear launch polywear_ros demo.launch.yaml [bag:=...]
# ROS 2 launch YAML frontend; the subset polywear launch runs is docs/decisions.md D28.
launch:
  - arg:
      name: bag
      default: $(find-pkg-share polywear_ros)/data/demo_bag
      description: rosbag2 bag to replay (folder); the bundled demo bag by default
  - arg:
      name: rate
      default: "4.0"
      description: replay rate, bag seconds per wall second (also vehicle_dynamics' pace)
  - arg:
      name: alert_log
      default: out/demo/alerts.jsonl
      description: the monitor's alert log (JSON lines), relative to the working folder
  - node:
      pkg: polywear_ros
      exec: oor_estimator
      name: oor_estimator
      param:
        - from: $(find-pkg-share polywear_ros)/config/demo_oor_estimator.yaml
      on_exit: shutdown
  - node:
      pkg: polywear_ros
      exec: monitor
      name: monitor
      param:
        - from: $(find-pkg-share polywear_ros)/config/demo_monitor.yaml
        - name: alert_log
          value: $(var alert_log)
      on_exit: shutdown
  # Ends after its 40 s of simulation; the others keep running (no on_exit).
  - node:
      pkg: polywear_ros
      exec: vehicle_dynamics
      name: vehicle_dynamics
      param:
        - from: $(find-pkg-share polywear_ros)/config/demo_vehicle_dynamics.yaml
        - name: realtime_factor
          value: $(var rate)
  # Started 1 s later, once the subscribers are up; its end does not stop the suite
  # (polywear demo stops it when the estimates are in; under ros2 launch, Ctrl-C).
  - timer:
      period: 1.0
      children:
        - node:
            pkg: polywear_ros
            exec: bag_replay
            name: bag_replay
            param:
              - from: $(find-pkg-share polywear_ros)/config/demo_bag_replay.yaml
              - name: bag_path
                value: $(var bag)
              - name: rate
                value: $(var rate)
