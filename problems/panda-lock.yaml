# Franka Emika Panda (the URDF feasplan ships, robot: panda) made non-redundant by locking panda_joint3 at 0:
# six free joints (panda_joint1, 2, 4, 5, 6, 7) and the 6-coordinate pose task of panda_link8.
# With q3 = 0 joints 2 and 4 are parallel; with q1 = q5 = 0 the arm lies in the x-z plane and
# joints 2, 4, 6 are parallel, so J splits into an in-plane block (x, z, φy: joints 2, 4, 6) and
# an out-of-plane block (y, φx, φz: joints 1, 5, 7). The in-plane block is a planar 3R, singular
# when the axes of joints 2, 4 and 6 lie in one plane: the stretched elbow, which with the
# 0.0825 m offsets of links 3 and 4 is not q4 = 0 (outside the limits anyway) but
# q4 = −(atan2(0.0825, 0.316) + atan2(0.0825, 0.384)) ≈ −0.467002 [rad]. Rank 5 of 6
# (σ₆ ≈ 1e−16), a ≈ 0.118: only accelerations towards the shoulder (sign(a)·u_n) are feasible.
# q_singular lists the free joints [rad]; at it the tool is at (0.516262, 0, 0.965004) m.
# The goal is f(q_s) + 0.06·sign(a)·u_n + 0.03·u_1 + 0.03·u_2 (u_i: left singular vectors):
# 6 cm inwards and a little sideways and turned, in the chart centred at the singular pose.
problems:
  - name: panda-lock-elbow-exit
    robot: {urdf: ../feasplan/robots/data/panda.urdf, task: pose, lock: {panda_joint3: 0.0}}
    task: exit
    q_singular: [0.0, 0.3, -0.46700242365301164, 0.0, 1.8, 0.785]
    goal: [0.494573, 0.009634, 0.904918, 0.003763, -0.032703, -0.011947]
    path: line
    # franka_description speeds [rad/s] and Franka's acceleration limits [rad/s²] of the
    # free joints 1, 2, 4, 5, 6, 7
    limits: {joint_velocity: [2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
             joint_acceleration: [15, 7.5, 12.5, 15, 20, 20]}
    expect: ok
