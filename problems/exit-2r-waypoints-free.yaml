problems:
  # Through a waypoint: a smooth Bézier path (osqp QP) that leaves with ξ'(0) = 0 and its
  # acceleration on the feasible side sign(a)·u_n, then passes the waypoint exactly.
  - name: exit-2r-waypoints
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [1.0, 1.0]
    path: {waypoints: [[1.5, 0.5]]}
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
  # Free path: optimised in joint space (casadi/ipopt; the goal is a non-linear constraint).
  - name: exit-2r-free
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [0.3, 1.2]
    path: free
    limits: {joint_velocity: [2.0, 2.0], joint_acceleration: [20, 20]}
