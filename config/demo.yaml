# wbk_node on the bundled demo humanoid; the URDF comes from wbk_demo on robot_description.
wbk:
  ros__parameters:
    contact_frames: [l_sole, r_sole]
    contact_model: point
    reference_frame: LOCAL_WORLD_ALIGNED
    slip_threshold: 0.05
    contact_detection: wrench
    publish_leg_odometry: true
    task_frames: [l_hand, r_hand]
