# Singularities with a = 0, where Proposition 3.2 forbids leaving along the lost direction
# u_n from rest. Each q_s lies on a self-motion (the pose fixed, the robot singular all
# along, u_n turning), so the plan is two phases on one time axis: the self-motion, at rest
# at both ends, to a configuration where the requested direction lies in Im J, then an
# ordinary exit (an approach: the mirror). See docs/method.md §7.
problems:
  # Equal links folded: the tip sits on the base and q1 is free. To leave along +x the arm
  # first turns q1 by π/2 with the tip fixed (0.885 s), then opens along the line (0.251 s).
  - name: exit-2r-folded
    robot: planar2r
    task: exit
    q_singular: folded
    goal: [0.3, 0.0]
    limits: {joint_velocity: [2.0, 2.0]}
  # PUMA 560 at its wrist singularity (q5 = 0: axes 4 and 6 aligned), asked to rotate the
  # tool about the lost axis n = z4 × z5 (φx). The self-motion counter-rotates q4 and q6 by
  # π/2 (0.564 s); then q5 alone produces the rotation (0.200 s).
  - name: puma560-wrist-exit
    robot: puma560
    task: exit
    q_singular: wrist
    goal: [0.3256, -0.1500, 1.4091, 0.2, 0.0, 0.0]
    path: line
    limits: {joint_velocity: [2.5, 2.5, 2.5, 5, 5, 5]}
  # The mirror: arrive at the PUMA wrist singularity from where the exit above ends.
  - name: puma560-wrist-approach
    robot: puma560
    task: approach
    q_singular: wrist
    q_start: [0.000153568086, 0.785291175368, -0.785095687757, -1.569987180088, -0.200334906402, 1.569813964758]
    limits: {joint_velocity: [2.5, 2.5, 2.5, 5, 5, 5]}
  # UR5 at its wrist singularity (q5 = 0: axes 2, 3, 4 and 6 parallel): the self-motion is
  # a curve through joints 2, 3, 4 and 6, traced numerically; rotate the tool by 0.3 rad
  # about x.
  - name: ur5-wrist-exit
    robot: ur5
    task: exit
    q_singular: wrist
    goal: [-0.0901, -0.1914, 0.734, 0.3, 0.0, 0.0]
    limits: {joint_velocity: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14], joint_acceleration: [15, 15, 15, 15, 15, 15]}
