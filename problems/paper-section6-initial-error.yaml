# Section 6 with an initial joint error q(0) = (0, 1e−3).
problems:
  # The open loop cannot remove an initial error: it keeps ~1e−3 to the end, as the paper
  # shows. Shipped to show that verdict (expect: failed).
  - name: paper-section6-error-open-loop
    robot: planar2r
    task: track
    q_singular: [0.0, 0.0]
    trajectory: {x: ["2 - t^2", "0"], duration: 1.0}
    verify: {controller: open_loop, initial_error: [0.0, 1.0e-3]}
    expect: failed
  # The closed loop of Section 5 (gain along u_n growing from 0: k_n(t) = c·min(t, T))
  # removes it: the final error is ~5e−8, as in the paper. But the verification checks the
  # exported motion's q̈ (a track exports its simulated motion), and the correction starts
  # with q̈ ≈ 4000 rad/s² (200 × the 2R's 20 rad/s²), above 20 rad/s² for its first 2.5 ms:
  # no arm follows that start, so the verdict is failed (joint_acceleration).
  - name: paper-section6-error-closed-loop
    robot: planar2r
    task: track
    q_singular: [0.0, 0.0]
    trajectory: {x: ["2 - t^2", "0"], duration: 1.0}
    verify:
      controller: closed_loop
      initial_error: [0.0, 1.0e-3]
      gains: {k: [10, 10], c: 50, T: 0.2}
      tolerance: 1.0e-7
    expect: failed
