//! Loading a plugin library: the one entry symbol, then the ABI version, the struct sizes, the
//! names and the counts, before anything else of the library is called. Loaded libraries are kept
//! for the rest of the process (a process-wide table, one entry per canonical path), so a
//! library is never unloaded while a law, a state or a function pointer of it is alive; every law
//! also holds its library in an `Arc`.

use crate::abi;
use std::ffi::{CStr, c_char};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use strata::plugin::registry::{ParamDefault, ParamRange};
use strata::plugin::{ParamSpec, StateField};

/// Largest accepted counts (a sanity bound against garbage tables).
const MAX_LAWS: u32 = 1024;
const MAX_PROPERTIES: u32 = 256;
const MAX_STATE: u32 = 4096;

/// Why a library could not be loaded. Every message names the file.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadError {
    /// The file does not exist (or is not a file).
    Missing(PathBuf),
    /// The dynamic loader refused it.
    Open {
        /// The library.
        path: PathBuf,
        /// The loader's message.
        reason: String,
    },
    /// The library does not export `strata_plugin`.
    MissingSymbol(PathBuf),
    /// The library was built against another version of `strata_plugin.h`.
    AbiVersion {
        /// The library.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// A struct has another size in the library than in the host.
    Size {
        /// The library.
        path: PathBuf,
        /// The C type.
        what: &'static str,
        /// Its size in the library.
        found: u32,
        /// Its size in the host.
        expected: usize,
    },
    /// A table is malformed (null pointer, bad name, count out of range, ...).
    Invalid {
        /// The library.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Missing(p) => write!(f, "plugin library {}: no such file", p.display()),
            Self::Open { path, reason } => write!(f, "plugin library {}: cannot be loaded: {reason}", path.display()),
            Self::MissingSymbol(p) => write!(
                f,
                "plugin library {}: missing symbol `{}`: not a strata plugin (it must export \
                 `const StrataPlugin *strata_plugin(void)`, see strata_plugin.h)",
                p.display(),
                abi::ENTRY_SYMBOL
            ),
            Self::AbiVersion { path, found } => write!(
                f,
                "plugin library {}: wrong ABI version {found}; this strata loads version {} only: rebuild the \
                 plugin against this strata's strata_plugin.h",
                path.display(),
                abi::ABI_VERSION
            ),
            Self::Size { path, what, found, expected } => write!(
                f,
                "plugin library {}: struct size mismatch: sizeof({what}) is {found} bytes in the plugin and \
                 {expected} in strata: rebuild the plugin against this strata's strata_plugin.h",
                path.display()
            ),
            Self::Invalid { path, reason } => write!(f, "plugin library {}: {reason}", path.display()),
        }
    }
}

impl std::error::Error for LoadError {}

/// One material law of a loaded library, with its checked description.
pub struct MaterialEntry {
    /// Never read: keeps the library loaded while this entry, and every law configured from it,
    /// lives (on top of the process-wide table).
    _library: Arc<libloading::Library>,
    /// The library file.
    pub path: PathBuf,
    /// Registry name.
    pub name: &'static str,
    /// Description.
    pub description: &'static str,
    /// Parameter schema built from the declared properties (in declaration order).
    pub params: Vec<ParamSpec>,
    /// Doubles of state per point.
    pub n_state: usize,
    /// Output fields.
    pub fields: &'static [StateField],
    /// `abi::MATERIAL_*` flags.
    pub flags: u32,
    pub(crate) check: Option<abi::CheckFn>,
    pub(crate) init_state: abi::InitStateFn,
    pub(crate) update: abi::UpdateFn,
    pub(crate) moduli: abi::ModuliFn,
    pub(crate) density: abi::DensityFn,
}

/// One aging law of a loaded library.
pub struct AgingEntry {
    /// Never read: keeps the library loaded (see [`MaterialEntry`]).
    _library: Arc<libloading::Library>,
    /// The library file.
    pub path: PathBuf,
    /// Registry name.
    pub name: &'static str,
    /// Description.
    pub description: &'static str,
    /// Parameter schema built from the declared properties.
    pub params: Vec<ParamSpec>,
    pub(crate) check: Option<abi::CheckFn>,
    pub(crate) evaluate: abi::EvaluateFn,
}

impl fmt::Debug for MaterialEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "MaterialEntry({} from {})", self.name, self.path.display())
    }
}

impl fmt::Debug for AgingEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "AgingEntry({} from {})", self.name, self.path.display())
    }
}

/// A loaded, checked plugin library.
#[derive(Debug)]
pub struct PluginLibrary {
    /// Canonical path of the file.
    pub path: PathBuf,
    /// Group name declared by the library.
    pub name: String,
    /// Its material laws.
    pub materials: Vec<Arc<MaterialEntry>>,
    /// Its aging laws.
    pub agings: Vec<Arc<AgingEntry>>,
}

impl PluginLibrary {
    /// The material law named `name`, or an error listing the library's laws.
    pub fn material(&self, name: &str) -> Result<Arc<MaterialEntry>, String> {
        self.materials.iter().find(|m| m.name == name).cloned().ok_or_else(|| {
            let names: Vec<&str> = self.materials.iter().map(|m| m.name).collect();
            format!("{} exports no material law `{name}`; it has: {}", self.path.display(), names.join(", "))
        })
    }
    /// The aging law named `name`, or an error listing the library's aging laws.
    pub fn aging(&self, name: &str) -> Result<Arc<AgingEntry>, String> {
        self.agings.iter().find(|a| a.name == name).cloned().ok_or_else(|| {
            let names: Vec<&str> = self.agings.iter().map(|a| a.name).collect();
            format!("{} exports no aging law `{name}`; it has: {}", self.path.display(), names.join(", "))
        })
    }
}

/// Every library loaded by this process, never unloaded.
static LOADED: Mutex<Vec<Arc<PluginLibrary>>> = Mutex::new(Vec::new());

/// Loads (once per process and canonical path) and checks the plugin library at `path`.
pub fn open(path: &Path) -> Result<Arc<PluginLibrary>, LoadError> {
    if !path.is_file() {
        return Err(LoadError::Missing(path.to_path_buf()));
    }
    let canonical = path.canonicalize().map_err(|_| LoadError::Missing(path.to_path_buf()))?;
    let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(lib) = loaded.iter().find(|l| l.path == canonical) {
        return Ok(lib.clone());
    }
    let lib = Arc::new(load(&canonical)?);
    loaded.push(lib.clone());
    Ok(lib)
}

fn load(path: &Path) -> Result<PluginLibrary, LoadError> {
    let invalid = |reason: String| LoadError::Invalid { path: path.to_path_buf(), reason };
    // SAFETY: loading runs the library's initialisers; a strata plugin library has none that
    // matter (the ABI asks only for static tables and pure functions). This is the one trust
    // decision of the loader: the scene names the library.
    let library = unsafe { libloading::Library::new(path) }
        .map_err(|e| LoadError::Open { path: path.to_path_buf(), reason: e.to_string() })?;
    let library = Arc::new(library);
    // SAFETY: the symbol is declared as `const StrataPlugin *strata_plugin(void)` in the header;
    // the type below is that signature. The pointer is copied out and used while `library` lives.
    let entry: abi::EntryFn = unsafe {
        *library.get::<abi::EntryFn>(abi::ENTRY_SYMBOL.as_bytes()).map_err(|_| LoadError::MissingSymbol(path.into()))?
    };
    // SAFETY: calling the entry point with no arguments, as declared.
    let table = unsafe { entry() };
    if table.is_null() {
        return Err(invalid("`strata_plugin()` returned a null pointer".into()));
    }
    // The version and the table's own size are the first two u32 of every version of the ABI:
    // read them before trusting the rest of the layout.
    // SAFETY: `table` is non-null and points to at least the two leading u32 of a StrataPlugin.
    let (version, plugin_size) = unsafe { (table.cast::<u32>().read(), table.cast::<u32>().add(1).read()) };
    if version != abi::ABI_VERSION {
        return Err(LoadError::AbiVersion { path: path.into(), found: version });
    }
    let size = |what: &'static str, found: u32, expected: usize| {
        if found as usize == expected {
            Ok(())
        } else {
            Err(LoadError::Size { path: path.into(), what, found, expected })
        }
    };
    size("StrataPlugin", plugin_size, size_of::<abi::Plugin>())?;
    // SAFETY: version and size match, so the pointee is a StrataPlugin of this layout.
    let p: abi::Plugin = unsafe { table.read() };
    size("StrataMaterial", p.material_size, size_of::<abi::Material>())?;
    size("StrataAging", p.aging_size, size_of::<abi::Aging>())?;
    size("StrataProperty", p.property_size, size_of::<abi::Property>())?;
    size("StrataField", p.field_size, size_of::<abi::Field>())?;
    size("StrataMaterialInput", p.input_size, size_of::<abi::MaterialInput>())?;
    size("StrataMaterialOutput", p.output_size, size_of::<abi::MaterialOutput>())?;
    size("StrataAgingValues", p.aging_values_size, size_of::<abi::AgingValues>())?;

    // SAFETY (all `text` calls below): the header requires static NUL-terminated strings.
    let name = unsafe { text(p.name) }.map_err(|e| invalid(format!("plugin name: {e}")))?;
    if p.n_materials > MAX_LAWS || p.n_agings > MAX_LAWS {
        return Err(invalid(format!(
            "n_materials = {}, n_agings = {}: at most {MAX_LAWS} each",
            p.n_materials, p.n_agings
        )));
    }
    if p.n_materials + p.n_agings == 0 {
        return Err(invalid("the plugin exports no material and no aging law".into()));
    }
    // SAFETY: counts checked, pointers checked for null by `slice`; the header asks for arrays of
    // these lengths.
    let materials =
        unsafe { slice(p.materials, p.n_materials) }.ok_or_else(|| invalid("`materials` is null".into()))?;
    let agings = unsafe { slice(p.agings, p.n_agings) }.ok_or_else(|| invalid("`agings` is null".into()))?;

    let mut lib =
        PluginLibrary { path: path.into(), name: name.to_string(), materials: Vec::new(), agings: Vec::new() };
    for (i, m) in materials.iter().enumerate() {
        let entry = material_entry(&library, path, m).map_err(|e| invalid(format!("materials[{i}]: {e}")))?;
        if lib.materials.iter().any(|other| other.name == entry.name) {
            return Err(invalid(format!("materials[{i}]: the name `{}` is used twice", entry.name)));
        }
        lib.materials.push(Arc::new(entry));
    }
    for (i, a) in agings.iter().enumerate() {
        let entry = aging_entry(&library, path, a).map_err(|e| invalid(format!("agings[{i}]: {e}")))?;
        if lib.agings.iter().any(|other| other.name == entry.name) {
            return Err(invalid(format!("agings[{i}]: the name `{}` is used twice", entry.name)));
        }
        lib.agings.push(Arc::new(entry));
    }
    Ok(lib)
}

fn material_entry(library: &Arc<libloading::Library>, path: &Path, m: &abi::Material) -> Result<MaterialEntry, String> {
    // SAFETY: static strings and arrays of the declared lengths, as the header requires.
    let name = identifier(unsafe { text(m.name) }.map_err(|e| format!("name: {e}"))?)?;
    let context = |e: String| format!("`{name}`: {e}");
    let description = unsafe { text(m.description) }.map_err(|e| context(format!("description: {e}")))?;
    let params = properties(m.properties, m.n_properties).map_err(context)?;
    if m.n_state > MAX_STATE {
        return Err(context(format!("n_state = {} is above {MAX_STATE}", m.n_state)));
    }
    let known = abi::MATERIAL_AGES | abi::MATERIAL_FLOWS | abi::MATERIAL_TAKES_AGING;
    if m.flags & !known != 0 {
        return Err(context(format!("unknown flags {:#x} (known: {known:#x})", m.flags & !known)));
    }
    if m.n_fields > MAX_STATE {
        return Err(context(format!("n_fields = {} is above {MAX_STATE}", m.n_fields)));
    }
    // SAFETY: as above.
    let raw_fields = unsafe { slice(m.fields, m.n_fields) }.ok_or_else(|| context("`fields` is null".into()))?;
    let mut fields = Vec::new();
    let mut components = 0u64;
    for (k, f) in raw_fields.iter().enumerate() {
        // SAFETY: as above.
        let field = identifier(unsafe { text(f.name) }.map_err(|e| context(format!("fields[{k}].name: {e}")))?)
            .map_err(|e| context(format!("fields[{k}]: {e}")))?;
        if f.components == 0 {
            return Err(context(format!("fields[{k}] `{field}` has 0 components")));
        }
        components += u64::from(f.components);
        fields.push(StateField { name: field, components: f.components as usize });
    }
    if components > u64::from(m.n_state) {
        return Err(context(format!(
            "the fields take {components} state values but n_state = {} (fields are read from the state)",
            m.n_state
        )));
    }
    let required = |f: Option<()>, what: &str| f.ok_or_else(|| context(format!("`{what}` is null")));
    required(m.init_state.map(|_| ()), "init_state")?;
    required(m.update.map(|_| ()), "update")?;
    required(m.moduli.map(|_| ()), "moduli")?;
    required(m.density.map(|_| ()), "density")?;
    Ok(MaterialEntry {
        _library: library.clone(),
        path: path.into(),
        name,
        description,
        params,
        n_state: m.n_state as usize,
        fields: Box::leak(fields.into_boxed_slice()),
        flags: m.flags,
        check: m.check,
        init_state: m.init_state.expect("checked"),
        update: m.update.expect("checked"),
        moduli: m.moduli.expect("checked"),
        density: m.density.expect("checked"),
    })
}

fn aging_entry(library: &Arc<libloading::Library>, path: &Path, a: &abi::Aging) -> Result<AgingEntry, String> {
    // SAFETY: static strings and arrays of the declared lengths, as the header requires.
    let name = identifier(unsafe { text(a.name) }.map_err(|e| format!("name: {e}"))?)?;
    let context = |e: String| format!("`{name}`: {e}");
    let description = unsafe { text(a.description) }.map_err(|e| context(format!("description: {e}")))?;
    let params = properties(a.properties, a.n_properties).map_err(context)?;
    let evaluate = a.evaluate.ok_or_else(|| context("`evaluate` is null".into()))?;
    Ok(AgingEntry { _library: library.clone(), path: path.into(), name, description, params, check: a.check, evaluate })
}

/// The parameter schema of a property table.
fn properties(ptr: *const abi::Property, n: u32) -> Result<Vec<ParamSpec>, String> {
    if n > MAX_PROPERTIES {
        return Err(format!("n_properties = {n} is above {MAX_PROPERTIES}"));
    }
    // SAFETY: an array of `n` properties, as the header requires.
    let props = unsafe { slice(ptr, n) }.ok_or("`properties` is null")?;
    let mut specs: Vec<ParamSpec> = Vec::new();
    for (k, p) in props.iter().enumerate() {
        let at = |e: String| format!("properties[{k}]: {e}");
        // SAFETY: static strings, as the header requires.
        let name = identifier(unsafe { text(p.name) }.map_err(|e| at(format!("name: {e}")))?).map_err(at)?;
        let unit = unsafe { text(p.unit) }.map_err(|e| at(format!("unit: {e}")))?;
        let description = unsafe { text(p.description) }.map_err(|e| at(format!("description: {e}")))?;
        if specs.iter().any(|s| s.name == name) {
            return Err(at(format!("the property name `{name}` is used twice")));
        }
        if p.min.is_nan() || p.max.is_nan() || p.min > p.max || p.min == f64::INFINITY || p.max == f64::NEG_INFINITY {
            return Err(at(format!("`{name}`: the range [{}, {}] is empty or not a number", p.min, p.max)));
        }
        let range = ParamRange::Number {
            min: p.min.is_finite().then_some(p.min),
            exclusive_min: p.min_exclusive != 0 && p.min.is_finite(),
            max: p.max.is_finite().then_some(p.max),
        };
        let default = if p.has_default != 0 {
            let d = p.default_value;
            let below = if p.min_exclusive != 0 { d <= p.min } else { d < p.min };
            if !d.is_finite() || below || d > p.max {
                return Err(at(format!("`{name}`: the default {d} is outside its range")));
            }
            ParamDefault::Number(d)
        } else {
            ParamDefault::Required
        };
        specs.push(ParamSpec { name, unit, description, range, default });
    }
    Ok(specs)
}

/// A static NUL-terminated UTF-8 string of the plugin, copied and leaked (libraries are loaded
/// once per process, so this is bounded by the size of their tables).
///
/// # Safety
/// `ptr` is null or points to a NUL-terminated string.
unsafe fn text(ptr: *const c_char) -> Result<&'static str, String> {
    if ptr.is_null() {
        return Err("null string".into());
    }
    // SAFETY: non-null and NUL-terminated (caller).
    let s = unsafe { CStr::from_ptr(ptr) }.to_str().map_err(|_| "not UTF-8".to_string())?;
    Ok(Box::leak(s.to_owned().into_boxed_str()))
}

/// `[a-z][a-z0-9_]*`: the names scenes use as keys.
fn identifier(name: &'static str) -> Result<&'static str, String> {
    let mut chars = name.chars();
    let ok = chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if ok { Ok(name) } else { Err(format!("`{name}` is not a valid name ([a-z][a-z0-9_]*)")) }
}

/// The array `ptr[0..n]`, or `None` for a null pointer with `n > 0`.
///
/// # Safety
/// `ptr` is null or points to `n` initialised values that outlive the process's use of them
/// (static data of a library that is never unloaded).
unsafe fn slice<T>(ptr: *const T, n: u32) -> Option<&'static [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null, `n` values (caller); the library is never unloaded.
    Some(unsafe { std::slice::from_raw_parts(ptr, n as usize) })
}
