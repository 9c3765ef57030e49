cameras:
  agentview:
    topic: /agentview/image_raw/compressed
  wrist:
    topic: /wrist/image_raw/compressed
fps: 20
gripper:
  closed: 0.0
  joint: panda_finger_joint1
  open: 0.08
  scale: 2.0
  topic: /joint_states
joints:
  names:
  - panda_joint1
  - panda_joint2
  - panda_joint3
  - panda_joint4
  - panda_joint5
  - panda_joint6
  - panda_joint7
  topic: /joint_states
reference_camera: agentview
robot:
  base_frame: panda_link0
  ee_frame: panda_hand_tcp
  name: panda
  urdf: example-robot-data:panda_description/urdf/panda.urdf
task: place the red cube on the left plate, then the green cylinder on the right plate
