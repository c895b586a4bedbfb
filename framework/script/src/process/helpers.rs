//! The functions a process script can call: path shapes and combinators (type `Path`, a
//! [`NozzlePath`]) and inlet-rate schedules (type `Rate`, a [`RateSchedule`]).

use crate::host::MAX_COLLECTION_SIZE;
use rhai::{Array, Dynamic, Engine, EvalAltResult};
use strata::process::Vector3;
use strata::process::{self as process, NozzlePath, RateSchedule};

type Fallible<T> = Result<T, Box<EvalAltResult>>;

/// A core error as a script error, prefixed with the helper's name (`line: ...`) unless the core
/// message starts with it.
fn named<T>(what: &str, r: Result<T, String>) -> Fallible<T> {
    r.map_err(|e| if e.starts_with(&format!("{what}:")) { e.into() } else { format!("{what}: {e}").into() })
}

/// A number (integer or float).
pub(crate) fn number(d: &Dynamic, what: &str) -> Fallible<f64> {
    d.as_float()
        .or_else(|_| d.as_int().map(|i| i as f64))
        .map_err(|t| format!("{what} must be a number, not {t}").into())
}

/// A point `[x, y, z]` of three numbers.
pub(crate) fn point(d: &Dynamic, what: &str) -> Fallible<Vector3<f64>> {
    let Some(a) = d.read_lock::<Array>() else {
        return Err(format!("{what} must be an array [x, y, z], not {}", d.type_name()).into());
    };
    if a.len() != 3 {
        return Err(format!("{what} must be an array [x, y, z] of 3 numbers, not of {}", a.len()).into());
    }
    let c = |k: usize| number(&a[k], &format!("{what}[{k}]"));
    Ok(Vector3::new(c(0)?, c(1)?, c(2)?))
}

/// A layer count: an integer (or integral float) from 1 to [`MAX_COLLECTION_SIZE`].
fn count(d: &Dynamic, what: &str) -> Fallible<usize> {
    let n = number(d, what)?;
    if n.fract() != 0.0 || !(1.0..=MAX_COLLECTION_SIZE as f64).contains(&n) {
        return Err(format!("{what} = {n}, expected a whole number from 1 to {MAX_COLLECTION_SIZE}").into());
    }
    Ok(n as usize)
}

fn describe_path(p: &mut NozzlePath) -> String {
    format!(
        "Path({} segments, {} layers, {} m, from t = {} s to {} s)",
        p.segment_count(),
        p.layers().len(),
        p.length(),
        p.start_time(),
        p.end_time()
    )
}

fn describe_rate(r: &mut RateSchedule) -> String {
    format!(
        "Rate({} from t = {} s to {} s, ramp {} s, {} pauses)",
        r.full_rate(),
        r.start(),
        r.stop(),
        r.ramp_time(),
        r.pauses().len()
    )
}

/// Registers the types `Path` and `Rate` and every helper.
pub(crate) fn register(engine: &mut Engine) {
    engine.register_type_with_name::<NozzlePath>("Path");
    engine.register_type_with_name::<RateSchedule>("Rate");
    engine.register_fn("to_string", describe_path).register_fn("to_debug", describe_path);
    engine.register_fn("to_string", describe_rate).register_fn("to_debug", describe_rate);
    register_shapes(engine);
    register_combinators(engine);
    register_rates(engine);
}

fn register_shapes(engine: &mut Engine) {
    engine.register_fn("line", |from: Dynamic, to: Dynamic, speed: Dynamic| {
        let (from, to) = (point(&from, "line: from")?, point(&to, "line: to")?);
        named("line", process::line(from, to, number(&speed, "line: speed")?))
    });
    engine.register_fn("polyline", |points: Array, speed: Dynamic| {
        let points: Vec<Vector3<f64>> = points
            .iter()
            .enumerate()
            .map(|(i, p)| point(p, &format!("polyline: points[{i}]")))
            .collect::<Fallible<_>>()?;
        named("polyline", process::polyline(&points, number(&speed, "polyline: speed")?))
    });
    engine.register_fn(
        "arc",
        |center: Dynamic, radius: Dynamic, start_angle: Dynamic, sweep: Dynamic, speed: Dynamic| {
            named(
                "arc",
                process::arc(
                    point(&center, "arc: center")?,
                    number(&radius, "arc: radius")?,
                    number(&start_angle, "arc: start_angle")?,
                    number(&sweep, "arc: sweep")?,
                    number(&speed, "arc: speed")?,
                ),
            )
        },
    );
    engine.register_fn("circle", |center: Dynamic, radius: Dynamic, speed: Dynamic| {
        let center = point(&center, "circle: center")?;
        named("circle", process::circle(center, number(&radius, "circle: radius")?, number(&speed, "circle: speed")?))
    });
    engine.register_fn(
        "rounded_rectangle",
        |center: Dynamic, size_x: Dynamic, size_y: Dynamic, corner_radius: Dynamic, speed: Dynamic| {
            let w = "rounded_rectangle";
            named(
                w,
                process::rounded_rectangle(
                    point(&center, &format!("{w}: center"))?,
                    number(&size_x, &format!("{w}: size_x"))?,
                    number(&size_y, &format!("{w}: size_y"))?,
                    number(&corner_radius, &format!("{w}: corner_radius"))?,
                    number(&speed, &format!("{w}: speed"))?,
                ),
            )
        },
    );
}

fn register_combinators(engine: &mut Engine) {
    engine.register_fn("layers", |path: NozzlePath, n: Dynamic, dz: Dynamic, time_gap: Dynamic| {
        let n = count(&n, "layers: n")?;
        named("layers", process::layers(&path, n, number(&dz, "layers: dz")?, number(&time_gap, "layers: time_gap")?))
    });
    engine.register_fn("+", |a: NozzlePath, b: NozzlePath| named("+", a.append(&b)));
    engine.register_fn("append", |a: NozzlePath, b: NozzlePath| named("append", a.append(&b)));
    engine.register_fn("stack", |a: NozzlePath, b: NozzlePath, time_gap: Dynamic| {
        named("stack", a.stack(&b, number(&time_gap, "stack: time_gap")?))
    });
    engine.register_fn("dwell", |path: NozzlePath, duration: Dynamic| {
        named("dwell", path.then_dwell(number(&duration, "dwell: duration")?))
    });
    engine.register_fn("start_at", |path: NozzlePath, t0: Dynamic| {
        named("start_at", path.with_start_time(number(&t0, "start_at: t0")?))
    });
    engine.register_fn("translate", |path: NozzlePath, offset: Dynamic| {
        Ok::<_, Box<EvalAltResult>>(path.translated(point(&offset, "translate: offset")?))
    });
    engine.register_fn("duration", |p: &mut NozzlePath| p.duration());
    engine.register_fn("length", |p: &mut NozzlePath| p.length());
    engine.register_fn("start_time", |p: &mut NozzlePath| p.start_time());
    engine.register_fn("end_time", |p: &mut NozzlePath| p.end_time());
    engine.register_fn("layer_count", |p: &mut NozzlePath| p.layers().len() as i64);
    engine.register_fn("dwells", |p: &mut NozzlePath| -> Array {
        p.dwell_intervals()
            .into_iter()
            .map(|(a, b)| Dynamic::from_array(vec![Dynamic::from_float(a), Dynamic::from_float(b)]))
            .collect()
    });
}

fn register_rates(engine: &mut Engine) {
    engine.register_fn("ramp", |start: Dynamic, stop: Dynamic, ramp_time: Dynamic, rate: Dynamic| {
        named(
            "ramp",
            RateSchedule::new(
                number(&start, "ramp: start")?,
                number(&stop, "ramp: stop")?,
                number(&ramp_time, "ramp: ramp_time")?,
                number(&rate, "ramp: rate")?,
            ),
        )
    });
    engine.register_fn("pause", |schedule: RateSchedule, from: Dynamic, to: Dynamic| {
        named("pause", schedule.with_pause(number(&from, "pause: from")?, number(&to, "pause: to")?))
    });
    engine.register_fn("flow_rate", |k_q: Dynamic, v: Dynamic, h: Dynamic, d: Dynamic| -> Fallible<f64> {
        Ok(process::flow_rate(
            number(&k_q, "flow_rate: k_q")?,
            number(&v, "flow_rate: v")?,
            number(&h, "flow_rate: h")?,
            number(&d, "flow_rate: d")?,
        ))
    });
}
