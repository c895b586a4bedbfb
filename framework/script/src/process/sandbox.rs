//! The sandboxed rhai engine of a process script: the limits of the study host (operations, call
//! depth, string and collection sizes, no `eval`, no modules) and a wall-clock limit per
//! evaluation that is kept per thread, so that concurrent calls from several threads each get
//! their own budget.

use crate::host::WALL_CLOCK_LIMIT;
use rhai::Engine;
use std::cell::Cell;
use std::time::Instant;

thread_local! {
    /// End of the wall-clock budget of the evaluation running on this thread.
    static DEADLINE: Cell<Option<Instant>> = const { Cell::new(None) };
}

/// Runs `evaluate` with a fresh wall-clock budget of [`WALL_CLOCK_LIMIT`] on this thread.
pub(crate) fn with_deadline<T>(evaluate: impl FnOnce() -> T) -> T {
    let outer = DEADLINE.with(|d| d.replace(Some(Instant::now() + WALL_CLOCK_LIMIT)));
    let result = evaluate();
    DEADLINE.with(|d| d.set(outer));
    result
}

/// An engine with the sandbox limits, `print`/`debug` to stderr prefixed with `file`, and
/// `register` applied (the helpers).
pub(crate) fn sandboxed_engine(file: &str, register: impl FnOnce(&mut Engine)) -> Engine {
    let mut engine = crate::host::limited_engine();
    engine.on_progress(|ops| {
        let late = || DEADLINE.with(|d| d.get()).is_some_and(|deadline| Instant::now() > deadline);
        if ops.is_multiple_of(4096) && late() {
            return Some(format!("wall-clock limit of {} s exceeded", WALL_CLOCK_LIMIT.as_secs()).into());
        }
        None
    });
    let name = file.to_string();
    engine.on_print(move |s| eprintln!("{name}: {s}"));
    let name = file.to_string();
    engine.on_debug(move |s, _, pos| match (pos.line(), pos.position()) {
        (Some(l), Some(c)) => eprintln!("{name}:{l}:{c}: {s}"),
        _ => eprintln!("{name}: {s}"),
    });
    register(&mut engine);
    engine
}
