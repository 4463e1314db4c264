rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data:
    ethd.namespace: /
    ethd.scenario: "name: fig09_switch\ndescription: Switch law with the right finger
      radius (R_f = R_f,true = 7.5 mm)\nduration: 4.5\nseed: 9\ncontroller:\n  mode:
      switch\n  finger_radius: 0.0075\nfinger:\n  radius: 0.0075\n  mass: 0.554\n
      \ stiffness: 135.0\n  damping: 6.45\n  tip_mass: 0.0\nsensors:\n  noise: true\ntrajectory:\n-
      - 0.0\n  - -0.03\n  - 0.42\n- - 0.3\n  - -0.03\n  - 0.42\n- - 2.0\n  - 0.045\n
      \ - 0.42\n- - 2.6\n  - 0.045\n  - 0.42\n- - 4.2\n  - -0.03\n  - 0.42\nscene:\n
      \ objects:\n  - id: wall\n    type: half_plane\n    point:\n    - 0.015\n    -
      0.0\n    normal:\n    - -1.0\n    - 0.0\n"
  duration:
    nanoseconds: 4500000000
  files:
  - duration:
      nanoseconds: 1999000000
    message_count: 11858
    path: bag_0.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  - duration:
      nanoseconds: 1999000000
    message_count: 11857
    path: bag_1.mcap
    starting_time:
      nanoseconds_since_epoch: 2000000000
  - duration:
      nanoseconds: 500000000
    message_count: 2972
    path: bag_2.mcap
    starting_time:
      nanoseconds_since_epoch: 4000000000
  message_count: 26687
  relative_file_paths:
  - bag_0.mcap
  - bag_1.mcap
  - bag_2.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - topic_metadata:
      name: /ethd/proximity
      offered_qos_profiles: []
      serialization_format: cdr
      type: ethd_msgs/msg/ProximityScan
      type_description_hash: RIHS01_d35edeb9bee9e5d735bce7c5762959862098c38981c514a269ed229e750e6d0f
    message_count: 1351
  - topic_metadata:
      name: /joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 4501
  - topic_metadata:
      name: /ethd/finger
      offered_qos_profiles: []
      serialization_format: cdr
      type: ethd_msgs/msg/FingerState
      type_description_hash: RIHS01_b49fa8c950a83cb199600f53ab3b26c578ecc47831f38e5883b996df515e7fe2
    message_count: 1351
  - topic_metadata:
      name: /ethd/contact
      offered_qos_profiles: []
      serialization_format: cdr
      type: ethd_msgs/msg/ContactState
      type_description_hash: RIHS01_2b77fad53201703aa14388717dd3deaab8e47788efb27962f5bef0622e503b3d
    message_count: 1351
  - topic_metadata:
      name: /ethd/controller_state
      offered_qos_profiles: []
      serialization_format: cdr
      type: ethd_msgs/msg/ControllerState
      type_description_hash: RIHS01_1a70af81fe78cf7ba31e30a662d9f302306c4ab7335ef8122426e507bc72e8b2
    message_count: 4501
  - topic_metadata:
      name: /ethd/joint_torques
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
    message_count: 4501
  - topic_metadata:
      name: /ethd/finger_truth
      offered_qos_profiles: []
      serialization_format: cdr
      type: ethd_msgs/msg/FingerTruth
      type_description_hash: RIHS01_a760055a0b1c685a86f915997f59ae84195fd4306eb5f3b51d35b6788b11f1d5
    message_count: 4501
  - topic_metadata:
      name: /clock
      offered_qos_profiles: []
      serialization_format: cdr
      type: rosgraph_msgs/msg/Clock
      type_description_hash: RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
    message_count: 4501
  - topic_metadata:
      name: /ethd/markers
      offered_qos_profiles: []
      serialization_format: cdr
      type: visualization_msgs/msg/MarkerArray
      type_description_hash: RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf
    message_count: 129
  version: 9
