# Node bag_replay (like ros2 bag play). Ranges: polywear_ros/io/schemas.py BAG_REPLAY.
bag_replay:
  ros__parameters:
    bag_path: data/demo_bag       # the bundled measured-style demo bag (relative to the working folder)
    rate: 1.0                     # bag seconds per wall second
    loop: false
    start_offset_s: 0.0           # s
    topics: []                    # all topics of the bag
    remap: []                     # e.g. ["/polywear/axlebox/measured:=/replayed"]
    publish_clock: false
    clock_rate_hz: 100.0          # Hz
    wait_for_subscribers: 1
    wait_timeout_s: 30.0          # s
    subscriber_settle_s: 0.5      # s: lets the subscriptions' side of DDS discovery catch up
    ack_timeout_s: 10.0           # s
    timing_log: ""
