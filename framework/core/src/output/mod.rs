//! Output: VTK XML (`.vtu` + `.pvd`) series, the per-step history CSV and the JSON run summary.
//! With `[nozzle.layer_bodies]` also the seed paper's layer post-processing (`layers/`).
//! Every file but the append-only history is written atomically (temporary file + rename).

mod atomic;
mod checkpoint;
mod directory;
mod fields;
mod history;
pub mod layers;
mod pvd;
mod run_writer;
mod scene_identity;
mod summary;
mod vtu;

pub use atomic::write_atomic;
pub use checkpoint::{
    Checkpoint, FORMAT_VERSION, LoadedCheckpoint, OutputState, clear_checkpoints, decode_checkpoint, encode_checkpoint,
    load_latest_checkpoint, write_checkpoint,
};
pub use directory::default_out_dir;
pub use fields::step_fields;
pub use history::{COLUMNS as HISTORY_COLUMNS, History, HistoryLayout};
pub use pvd::PvdSeries;
pub use run_writer::RunWriter;
pub use scene_identity::{RESUMABLE_KEYS, SceneIdentity};
pub use summary::{RunSummary, summarize};
pub use vtu::{VtuData, VtuField, VtuMesh, encode_vtu, write_vtu};
