//! What the book shows in each figure a run draws, beside what ours shows: the report's
//! captions (the book's drawings themselves are not reproduced).

/// What the book shows in the figure a file reproduces, and what ours shows.
pub(crate) fn describe(name: &str) -> (&'static str, &'static str) {
    match name {
        "fig12_5" => (
            "Fig. 12.5: the three-dimensional super-lattice initially, after 1000 and after 10,000 learning steps, \
             in the focal planes of camera 1 (left) and camera 2 (right), adjacent subnets joined, each node's subnet \
             depicted schematically.",
            "Ours: the top lattice's weights w_r at the configured snapshots, in both focal planes, the workspace's \
             edges in grey, each sub-lattice drawn small at its node.",
        ),
        "fig12_6" => (
            "Fig. 12.6: one subnet at the beginning, after 1000 and after 10,000 steps; left the first two components of \
             z_rp (camera 1's bar orientation), right the last two (camera 2's), each square the region -1 < x < 1; \
             camera 2's half ends in the upper half (the special end has the larger y there).",
            "Ours: the configured subnet's orientation weights in both cameras' planes, the unit circle dashed.",
        ),
        "fig12_7" => (
            "Fig. 12.7: the mean positioning error (% of the workspace length) and orientation error (degrees) against \
             learning steps, a test of 1000 cylinders every 100 steps; after 10,000 steps 0.6 % and 1.7 degrees.",
            "Ours: the same two curves of this run's tests.",
        ),
        "fig12_9" => (
            "Fig. 12.9: a stroboscopic rendering of a grasping movement that approaches the cylinder without collision.",
            "Ours: a successful grasp of the test set, every posture of the approach drawn.",
        ),
        "fig12_10" => (
            "Fig. 12.10: a second stroboscopic grasp, again successful.",
            "Ours: a failed grasp of the test set (the book shows none), to show how grasps fail.",
        ),
        "adaptation" => (
            "The book claims adaptation to changes of the arm and cameras but shows no figure of it.",
            "Ours: the errors around each change of the world during the run.",
        ),
        "feedback" => {
            ("The book makes one corrective move at test.", "Ours: the errors after K corrective moves.")
        }
        "analysis" => ("No counterpart in the book.", "Ours: where in the workspace the learned maps err."),
        "postures" => (
            "No counterpart in the book (its arm is the 5-DOF arm with gripper).",
            "Ours: a planar or URDF arm's postures after its corrections for the first test targets.",
        ),
        _ => ("", ""),
    }
}
