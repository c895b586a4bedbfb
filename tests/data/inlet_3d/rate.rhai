// Constant inlet rate of the free extrusion (tests/tests/inlet_3d.rs), m³/s.
let rate = 2.7e-5;
