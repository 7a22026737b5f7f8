# Shoulder singularities: the wrist centre (the tip, for elbow3) on the axis of joint 1, so
# the lost direction u_n moves it sideways off that axis. On the UR5 and the PUMA 560 the
# wrist offset makes a ≠ 0: one side of u_n is feasible from rest and the exit is direct.
# On elbow3 the tip sits on the base axis and q1 is free: a = 0, so the arm first turns q1
# (the self-motion, tip fixed) until the requested direction lies in Im J.
problems:
  # UR5 shoulder (q = [0, −0.924, −π/2, 0, π/2, 0]): 5 cm along sign(a)·u_n, which is mostly
  # −y with a small tool rotation (u_n = [0, −0.997, 0, 0, −0.082, 0]).
  - name: ur5-shoulder-exit
    robot: ur5
    task: exit
    q_singular: shoulder
    goal: [0.0657, -0.1590, 0.7898, 0.0, -0.0041, 0.0]
    limits: {joint_velocity: 2.0}
  # PUMA 560 shoulder: 5 cm along sign(a)·u_n = −y, the tool orientation held.
  - name: puma560-shoulder-exit
    robot: puma560
    task: exit
    q_singular: shoulder
    goal: [0.0, -0.2, 1.2972, 0.0, 0.0, 0.0]
    limits: {joint_velocity: 2.0}
  # elbow3 shoulder (tip on the base axis at z = 1.781, the arm in the x–z plane): 10 cm
  # along −y, which is u_n itself. The plan turns q1 by π/2 first, then leaves along the line.
  # (A goal along +x lies in Im J and is a direct exit.)
  - name: elbow3-shoulder-exit
    robot: elbow3
    task: exit
    q_singular: shoulder
    goal: [0.0, -0.1, 1.7806]
    limits: {joint_velocity: 2.0}
