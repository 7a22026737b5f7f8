# Motions along the singular set: the UR5 at its wrist singularity (q5 = 0, the axes of
# joints 4 and 6 aligned) moving its tool so that the arm stays singular all the way —
# q̇ = J⁺ẋ with no component along the lost direction (z = 0), q5 = 0 throughout.
problems:
  - name: ur5-wrist-down-along-the-set
    robot: ur5
    task: exit
    q_singular: [0.5, -1.2, 1.8, -2.0, 0.0, 0.3]
    goal: {position: [0.0, 0.0, -0.05], relative: true}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
  - name: ur5-wrist-spin-along-the-set
    # a 0.3 rad spin about the tool axis, by joints 4 and 6 (2·√(θ/a₆) = 0.245 s by joint 6 alone)
    robot: ur5
    task: exit
    q_singular: [0.5, -1.2, 1.8, -2.0, 0.0, 0.3]
    goal: {rotvec: [0.0, 0.0, 0.3], relative: true, frame: tool}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
