// Nozzle path of the 3D deposition (tests/tests/inlet_3d.rs; z up, outlet centre 2 cm above the
// bed): waits 0.6 s while the first material reaches the bed (h = 2 cm at v_in = Q/A = 3.3 cm/s),
// then 0.12 m along +x at v = 5 cm/s.
let h = 0.02;   // standoff, m
let path = line([0.0, 0.0, h], [0.12, 0.0, h], 0.05).start_at(0.6);
