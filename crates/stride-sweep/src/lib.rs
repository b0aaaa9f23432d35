//! One biped step assembled from robot and gait, and the step-length sweep.
