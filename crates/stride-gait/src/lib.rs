//! Walking pattern of the biped (Table I): q(s), q'(s), q''(s) and the path-projected constraint rows.
