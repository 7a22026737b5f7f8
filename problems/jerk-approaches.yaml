# Jerk-limited approaches along free paths, as Franka's controller needs them: ruckig's time
# law ends at rest with q̈ = 0, so the joints reach the fold as (T − t)^{3/2}; the verifying
# simulation steps onto ruckig's phase boundaries and halves its steps towards the arrival,
# which it checks to 1e−6 rad (adaptive steps ended 4e−6 and 1.4e−5 rad away).
problems:
  # The UR5 into its stretched elbow (problems/ur5-elbow.yaml) with v 3.14, a 10, j 100.
  - name: ur5-elbow-approach-jerk
    robot: ur5
    task: approach
    q_singular: elbow
    q_start: [0.3, -0.8, -0.7, -0.2, 1.2, 0.3]
    path: free
    limits: {joint_velocity: 3.14, joint_acceleration: 10, joint_jerk: 100}
    expect: ok
  # The locked Panda into its stretched elbow (problems/panda-lock.yaml) with Franka's jerk
  # limits [rad/s³] of the free joints 1, 2, 4, 5, 6, 7.
  - name: panda-lock-elbow-approach-jerk
    robot: {model: panda, lock: {panda_joint3: 0.0}}
    task: approach
    q_singular: [0.0, 0.3, -0.46700242365301164, 0.0, 1.8, 0.785]
    q_start: [0.2, 0.1, -1.2, 0.2, 1.5, 0.6]
    path: free
    limits: {joint_jerk: [7500, 3750, 6250, 7500, 10000, 10000]}
    expect: ok
