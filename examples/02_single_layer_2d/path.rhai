// Nozzle path of example 02 (2D longitudinal section: x along the print, y up): the outlet
// centre waits 0.8 s at x = 0, 2 cm above the bed, while the first material reaches the bed
// (2 cm at v_in = 2.5 cm/s), then moves 0.2 m along +x at the printing speed v = 5 cm/s.
let speed = 0.05;      // printing speed v, m/s
let standoff = 0.02;   // outlet height h above the bed, m

let path = line([0.0, standoff, 0.0], [0.2, standoff, 0.0], speed).start_at(0.8);
