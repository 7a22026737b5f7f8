# The paper's Section 6 (Chevallereau & Rabah, CESA'96): planar 2R at full extension,
# asked to follow ξ(t) = (2 − t², 0) straight in along the degenerate direction u_n = e1.
# J⁺ξ̇ stalls here; the open-loop SVD law (Theorem 4.1) follows it exactly, leaving with
# w(0) = ±(−1, 2). Expect a task error ~1e−15.
name: paper-section6
robot: {model: planar2r, l1: 1.0, l2: 1.0}
task: track
q_singular: [0.0, 0.0]
trajectory:
  x: ["2 - t^2", "0"]
  duration: 1.0
branch: 1
verify:
  controller: open_loop
