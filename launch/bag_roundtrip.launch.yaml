# Replay a bag and record it again: bag_record records the replayed topics until bag_replay
# has ended.
#   full ROS 2 Jazzy install: ros2 launch polywear_ros bag_roundtrip.launch.yaml [output:=...]
#   here (no launch package):  polywear launch polywear_ros bag_roundtrip.launch.yaml
# ROS 2 launch YAML frontend; the subset polywear launch runs is docs/decisions.md D28.
launch:
  - arg:
      name: bag
      default: $(find-pkg-share polywear_ros)/data/demo_bag
      description: rosbag2 bag to replay (folder); the bundled demo bag by default
  - arg:
      name: rate
      default: "1.0"
      description: replay rate, bag seconds per wall second
  - arg:
      name: topics
      default: "[/polywear/axlebox/measured, /polywear/vehicle/speed]"
      description: the topics replayed and recorded (a YAML list)
  - arg:
      name: output
      default: out/recorded
      description: bag folder to record into (must not exist), relative to the working folder
  - node:
      pkg: polywear_ros
      exec: bag_record
      name: bag_record
      param:
        - from: $(find-pkg-share polywear_ros)/config/bag_record.yaml
        - name: output
          value: $(var output)
        - name: topics
          value: $(var topics)
  # 1 s later, once the recorder subscribes; its end stops the launch (and the recorder,
  # which closes its bag on SIGINT).
  - timer:
      period: 1.0
      children:
        - node:
            pkg: polywear_ros
            exec: bag_replay
            name: bag_replay
            param:
              - from: $(find-pkg-share polywear_ros)/config/bag_replay.yaml
              - name: bag_path
                value: $(var bag)
              - name: rate
                value: $(var rate)
              - name: topics
                value: $(var topics)
            on_exit: shutdown
