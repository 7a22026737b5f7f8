problems:
  # Into full extension along a straight line: the exit it reverses must land on q_start;
  # the robot arrives at q_s = (0, 0) exactly (within 1e−6 rad), at rest.
  - name: approach-2r-line
    robot: planar2r
    task: approach
    q_singular: [0.0, 0.0]
    q_start: [0.4, 1.2]
    path: line
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
  # Free path (osqp: both ends fixed in joint space), with closed-loop verification.
  - name: approach-2r-free-closed-loop
    robot: planar2r
    task: approach
    q_singular: [0.0, 0.0]
    q_start: [-0.5, -0.9]
    path: free
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
    verify: {controller: closed_loop, gains: {k: 10, c: 50, T: 0.2}}
  # Jerk-limited into the stretched arm of unequal links (q_s = (0.7, 0)): the time law
  # must end exactly at the singular end, or the fold amplifies the gap (√(ε/|a|)).
  - name: approach-2r-jerk-limited
    robot: {model: planar2r, l1: 1.0, l2: 0.6}
    task: approach
    q_singular: [0.7, 0.0]
    q_start: [0.464153781542, 1.823476581937]
    path: line
    limits: {joint_velocity: [2.0, 1.5], joint_acceleration: [20, 10], joint_jerk: [200, 200]}
