# Planar 2R exits from full extension along straight lines, as fast as the joint limits
# allow (toppra), on each branch (+1: elbow to one side, −1: the other).
problems:
  # Radial exit to (1, 0): the joint path is a straight line in joint space, so the
  # time-optimal duration is known in closed form, (2π/3)/1.5 + 1.5/10 = 1.5463 s.
  - name: exit-2r-radial
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.0, 0.0]
    path: line
    branch: 1
    limits: {joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10]}
  - name: exit-2r-line-up
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.2, 0.6]
    path: line
    branch: 1
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
  - name: exit-2r-line-down
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.2, 0.6]
    path: line
    branch: -1
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
  # The same exit verified with the closed-loop law (Section 5): with no initial error it
  # must leave on the planned branch and follow the exported joint path.
  - name: exit-2r-line-down-closed-loop
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.2, 0.6]
    path: line
    branch: -1
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
    verify: {controller: closed_loop}
  # Unequal links, base turned: the planner picks the shorter branch; jerk-limited (ruckig).
  - name: exit-2r-jerk-limited
    robot: {model: planar2r, l1: 1.0, l2: 0.6}
    task: exit
    q_singular: [0.5, 0.0]
    goal: [0.8, 1.0]
    path: line
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20], joint_jerk: [200, 200]}
  # The same line under velocity limits only (acceleration 1e4): the time-optimal duration
  # is a quadrature of max_i |dq_i/ds|/v_i on the closed-form inverse kinematics (bench).
  - name: exit-2r-line-vlimits
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.2, 0.6]
    path: line
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [1.0e4, 1.0e4]}
  # The radial exit with a jerk limit: its joint path is the straight line q1 = −q2/2, so
  # the jerk-limited optimum is D/v + v/a + a/j = 1.6463 s (q2 binds).
  - name: exit-2r-radial-jerk
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.0, 0.0]
    path: line
    branch: 1
    limits: {joint_velocity: [1.5, 1.5], joint_acceleration: [10, 10], joint_jerk: [100, 100]}
