# Requests that cannot be met, so users see how feasplan says no (in the paper's terms).
problems:
  # From full extension the tool can only accelerate inwards (sign(a)·u_n = −e1): a goal
  # further out along u_n needs the opposite sign (Proposition 3.1).
  - name: infeasible-outward
    robot: planar2r
    task: exit
    q_singular: [0.0, 0.0]
    goal: [2.5, 0.0]
    limits: {joint_velocity: [2.0, 2.0]}
    expect: infeasible
  # A prescribed trajectory that pushes outward from full reach fails Section 3 at t = 0.
  - name: infeasible-track-outward
    robot: planar2r
    task: track
    q_singular: [0.0, 0.0]
    trajectory: {x: ["2 + t^2", "0"], duration: 0.5}
    expect: infeasible
