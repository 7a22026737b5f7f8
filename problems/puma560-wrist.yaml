# PUMA 560 at its wrist singularity (q5 = 0: axes 4 and 6 aligned). The null direction v_n
# counter-rotates joints 4 and 6 — a self-motion — so a = 0 exactly (Proposition 3.2): the
# tool cannot start rotating about the lost axis from rest. feasplan says so instead of
# planning a motion the robot cannot follow.
name: puma560-wrist-exit-infeasible
robot: puma560
task: exit
q_singular: wrist
goal: [0.3256, -0.1500, 1.4091, 0.2, 0.0, 0.0]   # rotate about the lost axis (φx)
path: line
limits: {joint_velocity: [2.5, 2.5, 2.5, 5, 5, 5]}
expect: infeasible
