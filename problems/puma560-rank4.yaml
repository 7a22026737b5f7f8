# The PUMA 560 with its elbow at the singular angle and its wrist aligned with q4 = 0: rank 4,
# two lost directions (docs/method.md §11). The exits from rest cover a closed half-plane of
# them; the other half is refused with one semidefinite certificate. Limits 2 rad/s, 15 rad/s².
problems:
  - name: puma560-rank4-down
    robot: puma560
    task: exit
    q_singular: [0.0, 0.7853981633974483, -1.5238184104468135, 0.0, 0.0, 0.0]
    goal: {position: [0.0, 0.0, -0.05], relative: true}
    limits: {joint_velocity: 2.0, joint_acceleration: 15.0}
  - name: puma560-rank4-up
    # refused: every motion from rest keeps ℓᵀẍ(0) ≥ 0, and up needs ℓᵀẍ(0) < 0
    robot: puma560
    task: exit
    q_singular: [0.0, 0.7853981633974483, -1.5238184104468135, 0.0, 0.0, 0.0]
    goal: {position: [0.0, 0.0, 0.05], relative: true}
    limits: {joint_velocity: 2.0, joint_acceleration: 15.0}
    expect: infeasible
  - name: puma560-rank4-tool-spin
    # joints 4 and 6 together, the wrist staying aligned: rank 5 all the way
    robot: puma560
    task: exit
    q_singular: [0.0, 0.7853981633974483, -1.5238184104468135, 0.0, 0.0, 0.0]
    goal: {rotvec: [0.0, 0.0, 0.3], relative: true, frame: tool}
    limits: {joint_velocity: 2.0, joint_acceleration: 15.0}
