// Inlet rate of the short two-layer 3D print as the whole model (tests/tests/layers_3d.rs):
// Q = k_Q v h d = 1 · 0.05 · 0.02 · 0.04 = 4e-5 m³/s from t = 0 to the end of the path, 3.8 s.
let q = 1.0 * 0.05 * 0.02 * 0.04;
let rate = ramp(0.0, 3.8, 0.0, q);
