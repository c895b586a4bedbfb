// Nozzle path of the short two-layer 3D print (tests/tests/layers_3d.rs; z up, the outlet centre
// on the symmetry plane y = 0): waits 0.6 s while the first material falls the standoff
// h = 2 cm, then two layers of 0.08 m at v = 5 cm/s, the second 2 cm (k_Q h) above the first,
// the nozzle jumping back to x = 0 at t = 2.2 s with no time gap; the path ends at 3.8 s.
let speed = 0.05;
let standoff = 0.02;
let length = 0.08;
let first = line([0.0, 0.0, standoff], [length, 0.0, standoff], speed);
let path = first.stack(first.translate([0.0, 0.0, standoff]), 0.0).start_at(0.6);
