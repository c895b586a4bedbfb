; The nozzle path of path.rhai as G-code (tests/tests/gcode_scene.rs), read as the 2D
; longitudinal section x = X, y = Z, in mm: 0.1 m along +x at 5 cm/s, a dwell of 0.5 s, then
; 0.12 m at 10 cm/s. E advances 1 per mm of path, so with volume_per_e = h · 1 mm = 2e-5 m² the
; rate from E is Q = k_Q v h with k_Q = 1 on both stretches.
G21
G90
M82
G0 X0 Y0 Z20          ; places the nozzle at the scene's nozzle.origin = [0, 0.02]
G1 X100 E100 F3000    ; 3000 mm/min = 5 cm/s
G4 P500               ; 0.5 s
G1 X220 E220 F6000    ; 10 cm/s
