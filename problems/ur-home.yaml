# The UR5 at its upright home [0, −π/2, 0, −π/2, 0, 0], the pose it powers up in: the elbow
# stretched, the wrist aligned and the wrist over the base axis at once — rank 3, three lost
# directions (docs/method.md §11). Limits 3 rad/s, 20 rad/s² on every joint; the orientation
# is held unless the goal turns it.
problems:
  - name: ur5-home-down
    # bends the elbow in the arm's plane; q1 = q5 = 0 all the way: rank 4 (wrist and
    # shoulder still singular)
    robot: ur5
    task: exit
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    goal: {position: [0.0, 0.0, -0.05], relative: true}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
  - name: ur5-home-tool-spin
    # joint 6 alone (2·√(0.3/20) = 0.245 s), rank 3 all the way
    robot: ur5
    task: exit
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    goal: {rotvec: [0.0, 0.0, 0.3], relative: true, frame: tool}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
  - name: ur5-home-along-x
    # refused with a certificate: the pose 5 cm along base x with the orientation held is
    # out of reach (least squares misses it by ~0.54·δ²)
    robot: ur5
    task: exit
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    goal: {position: [0.05, 0.0, 0.0], relative: true}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
    expect: infeasible
  - name: ur5-home-in
    # towards the base axis (+y): refused with a certificate
    robot: ur5
    task: exit
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    goal: {position: [0.0, 0.05, 0.0], relative: true}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
    expect: infeasible
  - name: ur5-home-escape
    # the fastest line to κ ≤ 17 among the directions U0·Q(z) that restore all three
    robot: ur5
    task: exit
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    goal: {escape: {condition_number: 17}}
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
  - name: ur5-home-approach
    # into the home from where the escape ends (κ = 17), along the line, arriving at rest
    robot: ur5
    task: approach
    q_singular: [0.0, -1.5707963267948966, 0.0, -1.5707963267948966, 0.0, 0.0]
    q_start: [-1.015064261399839, -1.387348636203359, -0.8529805900418777, -1.0055184345388983, 1.017501361805502,
              0.05492936504131161]
    limits: {joint_velocity: 3.0, joint_acceleration: 20.0}
