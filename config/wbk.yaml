# Default parameters of wbk_node (node name "wbk"), one per parameter spec:
#   wbk_node --ros-args --params-file config/wbk.yaml
wbk:
  ros__parameters:
    robot_description: ""
    urdf_path: ""
    floating_base: true
    base_frame: ""
    world_frame: ""
    links: []
    contact_frames: []
    contact_model: point
    reference_frame: LOCAL_WORLD_ALIGNED
    publish_rate: 0.0
    odom_timeout: 0.1
    slip_threshold: 0.05
    publish_jacobians: false
    require_all_joints: true
    contact_detection: fixed
    contact_force_on: 0.0
    contact_force_off: 0.0
    publish_leg_odometry: false
    task_frames: []
    publish_drift: false
    publish_momentum: false
    markers_rate: 30.0
    base_source: odometry
    use_imu_orientation: false
    imu_gyro_noise: 0.0003
    imu_accel_noise: 0.002
    imu_gyro_bias_walk: 0.00002
    imu_accel_bias_walk: 0.0003
    joint_velocity: auto
    joint_velocity_cutoff: 30.0
    joint_position_noise: 0.001
    joint_velocity_noise: 0.05
