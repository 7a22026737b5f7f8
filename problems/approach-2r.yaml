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
