//! Generic admissible regions in the (sddot, sdot^2) plane from path-projected linear constraints.
