// The seed paper's process-parameter families (§4, Tab. 1; shared/reference/parameters.md) around
// example 06's reference print in 3D (half model): nozzle diameter d, standoff h, flow-rate factor
// k_Q, printing speed v, d and h together at h/d = 0.5, and the time gap between layers. One family
// varies at a time, the others stay at the reference (d = 4 cm, h = 2 cm, k_Q = 1, v = 5 cm/s, no
// gap). Run with
//   strata study examples/06_three_layers_3d/study.rhai --jobs 2
// and draw the design charts of all families from its study.csv with `python -m strata_post
// study DIR --families d_family h_family ... --y eps_w2 ...` (README.md). 21 runs of 2–23 min
// each on one core; measured: 72.7 min with --jobs 2 on 2 cores (2026-12-21, other work
// on the machine part of the time).
let base = "study_base.toml";

let reference = #{ d: 0.04, h: 0.02, kq: 1.0, v: 0.05, gap: 0.0 };
let families = #{
    d: [0.02, 0.03, 0.05],
    h: [0.01, 0.015, 0.025, 0.03],
    kq: [0.8, 0.9, 1.1, 1.2],
    v: [0.025, 0.075, 0.1],
    dh: [0.02, 0.03, 0.05],          // d; h = d / 2
    gap: [15.0, 30.0, 60.0],
};

// The scene keys of one print: the half cylinder of material between the outlet (at the standoff
// h) and the inlet disk 2 cm above it, rings of about 1 cm and at least two (d = 2 cm: two rings
// of 5 mm; with one ring, three triangles across the half disk, the strand inverted its cells at
// 1 s); Δt ∝ 1/v as in the paper (0.01 s at 5 cm/s); three layers of 0.2 m with the gap before
// the second and the third.
fn layers3(d, h, kq, v, gap) {
    let rings = (d / 2.0 / 0.01).round().to_int();
    if rings < 2 { rings = 2; }
    let spacing = d / 2.0 / rings;
    #{
        "mesh.origin": [0.0, 0.0, h],
        "mesh.radius": d / 2.0,
        "mesh.divisions": [rings, 2],
        "nozzle.origin": [0.0, 0.0, h],
        "nozzle.width": d,
        "nozzle.standoff": h,
        "nozzle.spacing": spacing,
        "remeshing.parameters.spacing": spacing,
        "nozzle.flow_factor": kq,
        "nozzle.speed": v,
        "nozzle.time_gap": gap,
        "time.dt": 0.01 * 0.05 / v,
        "time.end": 3.0 * 0.2 / v + 2.0 * gap,
        "output.every": 0,
    }
}

let r = reference;
let runs = [#{ label: "reference", set: layers3(r.d, r.h, r.kq, r.v, r.gap) }];
for d in families.d { runs.push(#{ label: `d${d}`, set: layers3(d, r.h, r.kq, r.v, r.gap) }); }
for h in families.h { runs.push(#{ label: `h${h}`, set: layers3(r.d, h, r.kq, r.v, r.gap) }); }
for k in families.kq { runs.push(#{ label: `kq${k}`, set: layers3(r.d, r.h, k, r.v, r.gap) }); }
for v in families.v { runs.push(#{ label: `v${v}`, set: layers3(r.d, r.h, r.kq, v, r.gap) }); }
for d in families.dh { runs.push(#{ label: `dh${d}`, set: layers3(d, d / 2.0, r.kq, r.v, r.gap) }); }
for g in families.gap { runs.push(#{ label: `gap${g}`, set: layers3(r.d, r.h, r.kq, r.v, g) }); }

// Result columns (summary.json; its `layers` part is layers/summary.json, docs/output.md): the
// lowest layer's relative width change after 2 and 3 layers (the seed paper's Eq. 37, from the
// full print's widths at five planes of the layer's window), its relative height change, the
// peak time-averaged traction under the nozzle on layer 1 while layer 2 is printed and on layer
// 2 while layer 3 is, and the yield check of the substrate (1: plastic deformation expected). A
// family's x column is its parameter for the runs of that family and the reference, NaN
// otherwise, so that a plot against it shows that family alone.
fn metrics(s) {
    let n = s.scene.nozzle;
    let p = s.layers.pairs;
    let nan = 0.0 / 0.0;
    let at = |k, key| { let v = s.layers.instants.filter(|i| i.layers == k); if v.len() > 0 && v[0][key] != () { v[0][key] } else { 0.0 / 0.0 } };
    let peak = |k| { let v = p.filter(|q| q.upper_layer == k); if v.len() > 0 && v[0].peak_traction_pa != () { v[0].peak_traction_pa } else { 0.0 / 0.0 } };
    let yields = |k| { let v = p.filter(|q| q.upper_layer == k); if v.len() > 0 && v[0].plastic_expected == true { 1 } else { 0 } };
    let d = n.width; let h = n.standoff; let kq = n.flow_factor; let v = n.speed; let gap = n.time_gap;
    let is_ref = |x, y| (x - y).abs() < 1e-12;
    let others = |skip| {
        let ok = true;
        if skip != "d" && skip != "dh" && !is_ref.call(d, 0.04) { ok = false; }
        if skip != "h" && skip != "dh" && !is_ref.call(h, 0.02) { ok = false; }
        if skip != "kq" && !is_ref.call(kq, 1.0) { ok = false; }
        if skip != "v" && !is_ref.call(v, 0.05) { ok = false; }
        if skip != "gap" && !is_ref.call(gap, 0.0) { ok = false; }
        ok
    };
    #{
        eps_w2: at.call(2, "lowest_layer_relative_width_change"),
        eps_w3: at.call(3, "lowest_layer_relative_width_change"),
        eps_h2: at.call(2, "lowest_layer_relative_height_change"),
        eps_h3: at.call(3, "lowest_layer_relative_height_change"),
        peak_traction_on_1_pa: peak.call(2),
        peak_traction_on_2_pa: peak.call(3),
        yield_expected_1: yields.call(2),
        yield_expected_2: yields.call(3),
        d_family: if others.call("d") { d } else { nan },
        h_family: if others.call("h") { h } else { nan },
        kq_family: if others.call("kq") { kq } else { nan },
        v_family: if others.call("v") { v } else { nan },
        dh_family: if others.call("dh") && is_ref.call(h, d / 2.0) { d } else { nan },
        gap_family: if others.call("gap") { gap } else { nan },
        steps: s.counters.steps,
        seconds: s.wall_seconds,
    }
}
