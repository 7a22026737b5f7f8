# Three-joint arms out of full extension along straight lines (the planner picks the branch).
# Each goal is f(q_s) + d·sign(a)·u_n + l·u_1: d inwards along the degenerate direction,
# l along the first singular direction (planar 3R: d = 0.5, l = 0.3; elbow3: d = 0.4, l = 0.2).
problems:
  - name: exit-3r-line
    robot: planar3r
    task: exit
    q_singular: stretched
    goal: [2.0, 0.2631112264225893, 0.14412661978413618]
    path: line
    limits: {joint_velocity: [2.0, 2.0, 2.0], joint_acceleration: [20, 20, 20]}
  - name: exit-elbow3-line
    robot: elbow3
    task: exit
    q_singular: elbow
    goal: [1.1124355652982145, 0.0, 1.3732050807568876]
    path: line
    limits: {joint_velocity: [2.0, 2.0, 2.0], joint_acceleration: [20, 20, 20]}
