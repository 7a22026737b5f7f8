# Franka Emika Panda with all seven joints (robot: panda, feasplan/robots/data/panda.urdf):
# redundant for the pose task of its flange, so every singular configuration has a kernel of
# dimension ≥ 2 and the second-order test is a quadratic form on that kernel
# (docs/method.md §12). Limits: Franka's speeds and accelerations (the model's defaults).
problems:
  # The named `elbow`: in the arm's plane with q4* = −(atan(0.0825/0.316) + atan(0.0825/0.384))
  # the axes of joints 2, 4, 6 are parallel and their points on one line, rank 5 of 6. The
  # lost direction u (≈ the arm's line, (0.522, 0, 0.842) in position) is reached only towards
  # the shoulder: 5 cm inwards with the orientation held.
  - name: panda-elbow-inwards
    robot: panda
    task: exit
    q_singular: elbow
    goal: {position: [-0.0261, 0.0, -0.0421], relative: true}
    expect: ok
  # Outwards is refused with its certificate: the form on the kernel is semidefinite of the
  # other sign (every motion from rest has ℓᵀẍ(0) ≥ 0).
  - name: panda-elbow-outwards
    robot: panda
    task: exit
    q_singular: elbow
    goal: {position: [0.0261, 0.0, 0.0421], relative: true}
    expect: infeasible
  # Where a lock creates a singularity the real arm does not have: with panda_joint3 locked at
  # 0.337 σ_min is 7e−12, with all seven joints 0.189. 5 cm straight down, the orientation held.
  - name: panda-regular-where-the-lock-is-singular
    robot: panda
    task: exit
    q_singular: [-1.737, 1.339, 0.337, -2.761, 2.662, 1.509, -0.198]
    goal: {position: [0.0, 0.0, -0.05], relative: true}
    expect: ok
