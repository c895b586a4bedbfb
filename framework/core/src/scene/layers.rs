//! `[nozzle.layer_bodies]`: every layer of the nozzle's path printed as its own PFEM body, tied
//! to the layer below (engine/layers.rs; the seed paper's section 4).

use super::schema::{LayerBodiesSpec, RemeshingSpec};
use crate::engine::{LayerPlan, PfemBody};
use crate::model::Model;
use crate::plugin::{PluginKind, Registry, Remesher, Tying};

/// The bodies of a layered print and the ties of every layer to the one below.
type LayerBodies = (Vec<PfemBody>, Vec<Box<dyn Tying>>);

/// Name of the body and block of layer `k` (1-based).
pub fn layer_name(k: usize) -> String {
    format!("layer_{k}")
}

/// The bodies and ties of a layered print. Layer 1 is the initial mesh (all its blocks: the
/// material in the slot); layers 2… get blocks `layer_k` of the inlet block's material, bodies
/// `layer_k` with their own remesher, and a tie of `layer_k.surface` (target) to
/// `layer_{k−1}.surface` (source) by the plugin `spec.tying`; `make_remesher` builds the
/// scene's remesher (validated by the caller). Returns the bodies and the ties; sets the inlet's
/// layer plan.
pub(crate) fn layer_bodies(
    spec: &LayerBodiesSpec,
    remeshing: Option<&RemeshingSpec>,
    make_remesher: &dyn Fn() -> Result<Box<dyn Remesher>, String>,
    model: &mut Model,
    registry: &Registry,
) -> Result<LayerBodies, String> {
    let key = "nozzle.layer_bodies";
    let remeshing = remeshing.ok_or(format!("`{key}` prints every layer as a PFEM body: it needs `[remeshing]`"))?;
    if !remeshing.bodies.is_empty() {
        return Err(format!("`{key}` makes one body per layer: leave out `remeshing.bodies`"));
    }
    let inlet = model.process.inlet.as_ref().ok_or(format!("`{key}` needs the nozzle's inlet (`effects.inlet`)"))?;
    let changes = inlet.motion.layer_changes();
    if changes.is_empty() {
        return Err(format!(
            "`{key}`: the nozzle path has one layer; print several with `layers(...)` or `.stack(...)` in the path \
             script"
        ));
    }
    let first_block = inlet.block;
    let mesh = &mut model.mesh;
    let initial: Vec<String> = mesh.block_names.clone();
    let mut blocks = vec![first_block];
    for k in 2..=changes.len() + 1 {
        let name = layer_name(k);
        if mesh.block_names.contains(&name) {
            return Err(format!("`{key}`: the mesh already has a block `{name}`, which layer {k} would take"));
        }
        mesh.block_names.push(name);
        blocks.push(mesh.block_names.len() - 1);
        model.materials.push(model.materials[first_block].clone());
    }
    let mut bodies = Vec::with_capacity(blocks.len());
    for k in 1..=blocks.len() {
        let name = layer_name(k);
        let body_blocks: Vec<&str> =
            if k == 1 { initial.iter().map(String::as_str).collect() } else { vec![name.as_str()] };
        bodies.push(PfemBody::named(&name, &body_blocks, make_remesher()?));
    }
    let (info, _) = registry.get(PluginKind::Tying, &spec.tying).map_err(|e| format!("`{key}.tying`: {e}"))?;
    let mut ties = Vec::with_capacity(blocks.len() - 1);
    for k in 2..=blocks.len() {
        let mut table = spec.parameters.clone();
        for (param, body) in [("target", k), ("source", k - 1)] {
            if table.contains_key(param) {
                return Err(format!("`{key}.parameters.{param}`: set by the engine (layer_k.surface); leave it out"));
            }
            table.insert(param.into(), toml::Value::String(crate::engine::surface_set_name(&layer_name(body))));
        }
        let params = info.validate(Some(&table), &format!("{key}.parameters"))?;
        ties.push(registry.tying(&spec.tying, &params)?);
    }
    let inlet = model.process.inlet.as_mut().expect("checked above");
    inlet.layers = Some(LayerPlan { blocks, changes });
    Ok((bodies, ties))
}
