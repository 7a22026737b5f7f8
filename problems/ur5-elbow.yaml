# UR5 at its elbow singularity (q3 = 0, arm stretched; only the elbow is singular here).
# Task coordinates: tool position [m] and the orientation chart centred at the singular
# pose, φ = vee(A − Aᵀ)/√(1 + tr A), A = R0ᵀR [rad] — so f(q_singular) has φ = 0.
# At q_singular the tool is at (−0.6725, −0.1092, 0.7493); the degenerate direction u_n
# runs along the arm, and only accelerations towards the shoulder (sign(a)·u_n) are feasible.
problems:
  # Leave the stretched arm inwards along a straight line, rotating the tool a little.
  - name: ur5-elbow-exit
    robot: ur5
    task: exit
    q_singular: elbow
    goal: [-0.5847, -0.0414, 0.626, 0.0419, 0.0014, 0.1988]
    path: line
    limits: {joint_velocity: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14], joint_acceleration: [15, 15, 15, 15, 15, 15]}
  # Arrive at the elbow singularity exactly, from a bent-elbow configuration.
  - name: ur5-elbow-approach
    robot: ur5
    task: approach
    q_singular: elbow
    q_start: [0.3, -0.4354, -0.9, -0.5854, 1.6708, 0.3]
    path: free
    limits: {joint_velocity: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14], joint_acceleration: [15, 15, 15, 15, 15, 15]}
