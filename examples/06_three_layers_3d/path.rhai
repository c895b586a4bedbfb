// Nozzle path of example 06 (3D, z up, x along the print; the outlet centre on the symmetry plane
// y = 0): three layers of 0.2 m at the printing speed v = 5 cm/s, each one layer height
// (k_Q h = 2 cm) above the one before, the nozzle jumping back to x = 0 between layers with no
// time gap. The outlet waits 0.6 s at the start while the first material falls the standoff
// h = 2 cm (at v_in = Q/A ≈ 3.3 cm/s through the 2-ring half disk).
let speed = 0.05;        // printing speed v, m/s
let standoff = 0.02;     // outlet height h above the bed (and above each layer), m
let layer_height = 0.02; // the nominal layer height k_Q h, m
let length = 0.2;        // length of a layer, m
let time_gap = 0.0;      // pause between layers, s

let first = line([0.0, 0.0, standoff], [length, 0.0, standoff], speed);
let second = first.translate([0.0, 0.0, layer_height]);
let third = first.translate([0.0, 0.0, 2.0 * layer_height]);
let path = first.stack(second, time_gap).stack(third, time_gap).start_at(0.6);
