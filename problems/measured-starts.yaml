# Exits as a robot meets them: from measured configurations near a singularity (never
# exactly singular), and "escape" goals that leave the singular region for the point
# where MoveIt Servo (slow-down threshold κ = 17) can take over.
problems:
  - name: ur5-near-wrist-exit
    # the encoders read q5 = 0.001 rad (κ ≈ 2.4e4): planned from the measured q itself
    robot: ur5
    task: exit
    q_singular: [0.0, -0.785398, -1.570796, 0.0, 0.001, 0.0]
    goal: [-0.070027, -0.17145, 0.734028, 0.0, 0.0, 0.0]
    limits: {joint_velocity: [2, 2, 2, 2, 2, 2]}
  - name: ur5-near-wrist-flip
    # the same start, asked to turn the tool 0.2 rad about y: from q5 = 0.001 the wrist would
    # have to flip over a path a few mrad long, so the plan first moves the joints to the
    # nearest singular configuration q* (q5 = 0, 0.001 rad away), then plans from there
    robot: ur5
    task: exit
    q_singular: [0.0, -0.785398, -1.570796, 0.0, 0.001, 0.0]
    goal: [-0.090027, -0.19145, 0.734028, 0.0, 0.2, 0.0]
    limits: {joint_velocity: [2, 2, 2, 2, 2, 2]}
  - name: exit-2r-near-stretched
    # q2 = 0.01 rad from the stretched arm (κ ≈ 280): same motion as from q2 = 0
    robot: planar2r:l1=1,l2=0.6
    task: exit
    q_singular: [0.0, 0.01]
    goal: [1.2, 0.6]
    limits: {joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10]}
  - name: ur5-escape-elbow
    robot: ur5
    task: exit
    q_singular: elbow
    goal: {escape: {condition_number: 17}}
    limits: {joint_velocity: [2, 2, 2, 2, 2, 2]}
  - name: ur5-escape-wrist
    # a = 0 at the wrist: the escape turns the wrist through the self-motion first
    robot: ur5
    task: exit
    q_singular: wrist
    goal: {escape: {condition_number: 17}}
    limits: {joint_velocity: [2, 2, 2, 2, 2, 2]}
