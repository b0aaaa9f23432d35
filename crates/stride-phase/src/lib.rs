//! Generic phase-plane minimum-time solver: critical points, switching curve, periodic step, reachability.
