// Inlet rate of the short two-layer 3D print (tests/tests/layers_3d.rs), the half model's:
// Q = k_Q v h d/2 = 1 · 0.05 · 0.02 · 0.04 / 2 = 2e-5 m³/s from t = 0 to the end of the path, 3.8 s.
let q = 1.0 * 0.05 * 0.02 * 0.04 / 2.0;
let rate = ramp(0.0, 3.8, 0.0, q);
