# KUKA LBR iiwa 14 R820 with all seven joints (robot: iiwa14, feasplan/robots/data/iiwa14.urdf,
# from Drake's iiwa_description): redundant for the pose task of its flange. Its named
# `elbow` (0, π/4, 0, 0, 0, π/2, 0) has q4 = 0: shoulder, elbow and wrist centre on one line,
# rank 5 of 6, a 2-dimensional kernel (the elbow joint and the arm-angle self-motion). The
# form on the kernel is semidefinite: zero along the arm angle, which keeps the pose and the
# singularity exactly (docs/method.md §12). Limits: KUKA's speeds, Drake's accelerations.
problems:
  # Towards the shoulder: the only side the lost direction can be left to.
  - name: iiwa14-elbow-inwards
    robot: iiwa14
    task: exit
    q_singular: elbow
    goal: {position: [-0.0311, 0.0, -0.0390], relative: true}
    expect: ok
  # Away from the shoulder: the stretched arm cannot reach farther (certificate from rest).
  - name: iiwa14-elbow-outwards
    robot: iiwa14
    task: exit
    q_singular: elbow
    goal: {position: [0.0311, 0.0, 0.0390], relative: true}
    expect: infeasible
  # Sideways with the orientation held: the line lies in Im J but is tangent to the
  # workspace's boundary sphere, so it leaves the workspace at second order (certificate).
  - name: iiwa14-elbow-sideways
    robot: iiwa14
    task: exit
    q_singular: elbow
    goal: {position: [0.0, 0.05, 0.0], relative: true}
    expect: infeasible
  # Arrive at the stretched elbow exactly, at rest, from the regular `ready` pose.
  - name: iiwa14-ready-to-elbow
    robot: iiwa14
    task: approach
    q_singular: elbow
    q_start: ready
    path: line
    expect: ok
