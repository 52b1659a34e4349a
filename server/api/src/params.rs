//! Scene parameters: the active scene, per-parameter overrides and rig mappings, per scene.
//! Validated against the scene catalog (422 with the field on error), persisted atomically
//! to a JSON file (write a temp file, fsync, rename) and broadcast to every session.

use super::error::{ApiError, ApiResult};
use raybeat_core::rig::{Mapping, Rig};
use raybeat_core::scene;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Settings of one scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SceneSettings {
    /// Fixed values that replace the rig's output for these parameters.
    #[serde(default)]
    pub overrides: BTreeMap<String, f32>,
    /// Rig mappings replacing the scene's default drivers, keyed by parameter.
    #[serde(default)]
    #[schema(value_type = Object)]
    pub mappings: BTreeMap<String, Mapping>,
}

/// Everything persisted in `params.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamsStore {
    /// Increases by one on every accepted change.
    pub revision: u64,
    pub scene: String,
    #[serde(default)]
    pub scenes: BTreeMap<String, SceneSettings>,
}

/// What `GET /api/params` returns and `params_changed` carries: the active scene's view.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ParamsView {
    pub revision: u64,
    pub scene: String,
    pub overrides: BTreeMap<String, f32>,
    #[schema(value_type = Object)]
    #[cfg_attr(test, ts(type = "{ [key in string]: Mapping }"))]
    pub mappings: BTreeMap<String, Mapping>,
}

/// `PUT /api/params`: replaces the settings of `scene` and makes it active.
#[derive(Debug, Clone, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamsPut {
    pub scene: String,
    #[serde(default)]
    pub overrides: BTreeMap<String, f32>,
    #[serde(default)]
    #[schema(value_type = Vec<Object>)]
    pub mappings: Vec<Mapping>,
}

/// Largest parameter body accepted (PUT/PATCH): every scene's settings fit in a few kB.
pub const MAX_BODY_BYTES: usize = 64 * 1024;

/// `PATCH /api/params` and the WebSocket `set_params`: every field optional. An override
/// set to `null` is removed; `reset_mappings` names parameters that go back to their default driver.
#[cfg_attr(test, derive(ts_rs::TS))]
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamsPatch {
    #[serde(default)]
    pub scene: Option<String>,
    #[serde(default)]
    pub overrides: BTreeMap<String, Option<f32>>,
    #[serde(default)]
    #[schema(value_type = Vec<Object>)]
    #[cfg_attr(test, ts(type = "Array<Mapping>"))]
    pub mappings: Vec<Mapping>,
    #[serde(default)]
    pub reset_mappings: Vec<String>,
}

impl ParamsStore {
    pub fn new_default() -> Self {
        let scene = scene::catalog().default_scene().to_string();
        ParamsStore { revision: 0, scene, scenes: BTreeMap::new() }
    }

    /// Loads `path`; a missing file gives the defaults, an unreadable one an error naming it.
    pub fn load(path: &Path) -> raybeat_core::Result<Self> {
        match std::fs::read(path) {
            Ok(bytes) => {
                let mut s: ParamsStore = serde_json::from_slice(&bytes)
                    .map_err(|e| raybeat_core::Error::bad_input(path.display().to_string(), format!("not a params file: {e}")))?;
                if scene::catalog().get(&s.scene).is_none() {
                    s.scene = scene::catalog().default_scene().to_string();
                }
                Ok(s)
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Self::new_default()),
            Err(e) => Err(raybeat_core::Error::io(path, e)),
        }
    }

    /// Atomic write: readers see the old file or the new one, never half of one.
    pub fn save(&self, path: &Path) -> raybeat_core::Result<()> {
        use std::io::Write;
        let tmp: PathBuf = path.with_extension("json.tmp");
        let bytes = serde_json::to_vec_pretty(self).map_err(|e| raybeat_core::Error::Internal(e.to_string()))?;
        let mut f = std::fs::File::create(&tmp).map_err(|e| raybeat_core::Error::io(&tmp, e))?;
        f.write_all(&bytes).and_then(|_| f.sync_all()).map_err(|e| raybeat_core::Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| raybeat_core::Error::io(path, e))
    }

    pub fn view(&self) -> ParamsView {
        let s = self.scenes.get(&self.scene).cloned().unwrap_or_default();
        ParamsView { revision: self.revision, scene: self.scene.clone(), overrides: s.overrides, mappings: s.mappings }
    }

    pub fn put(&mut self, body: ParamsPut) -> ApiResult<()> {
        let def = scene_def(&body.scene, "scene")?;
        let mut settings = SceneSettings::default();
        for (name, v) in body.overrides {
            check_override(def, &name, v)?;
            settings.overrides.insert(name, v);
        }
        for (i, m) in body.mappings.into_iter().enumerate() {
            check_mapping(def, &m, &format!("mappings[{i}]"))?;
            settings.mappings.insert(m.param.clone(), m);
        }
        self.scene = body.scene.clone();
        self.scenes.insert(body.scene, settings);
        self.revision += 1;
        Ok(())
    }

    /// Applies a patch all-or-nothing: on any invalid field nothing changes.
    pub fn patch(&mut self, patch: ParamsPatch) -> ApiResult<()> {
        let scene_name = patch.scene.clone().unwrap_or_else(|| self.scene.clone());
        let def = scene_def(&scene_name, "scene")?;
        let mut settings = self.scenes.get(&scene_name).cloned().unwrap_or_default();
        for (name, v) in patch.overrides {
            match v {
                Some(v) => {
                    check_override(def, &name, v)?;
                    settings.overrides.insert(name, v);
                }
                None => {
                    settings.overrides.remove(&name);
                }
            }
        }
        for (i, m) in patch.mappings.into_iter().enumerate() {
            check_mapping(def, &m, &format!("mappings[{i}]"))?;
            settings.mappings.insert(m.param.clone(), m);
        }
        for name in patch.reset_mappings {
            settings.mappings.remove(&name);
        }
        self.scene = scene_name.clone();
        self.scenes.insert(scene_name, settings);
        self.revision += 1;
        Ok(())
    }

    /// A rig for the active scene with the user's mappings applied.
    pub fn rig(&self) -> (Rig, BTreeMap<String, f32>) {
        let view = self.view();
        let def = scene::catalog().get(&view.scene).expect("active scene is validated");
        let mut rig = Rig::for_scene(def);
        for m in view.mappings.values() {
            // Stored mappings were validated when accepted; a catalog change may retire a param.
            let _ = rig.set_mapping(m.clone());
        }
        (rig, view.overrides)
    }
}

fn scene_def(name: &str, field: &str) -> ApiResult<&'static scene::SceneDef> {
    scene::catalog()
        .get(name)
        .ok_or_else(|| ApiError::invalid(field, format!("unknown scene '{}' (GET /api/scenes lists them)", super::error::clip(name))))
}

fn check_override(def: &scene::SceneDef, name: &str, v: f32) -> ApiResult<()> {
    let field = format!("overrides.{}", super::error::clip(name));
    let p = def
        .params
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| ApiError::invalid(&field, format!("scene '{}' has no such parameter", def.name)))?;
    if !v.is_finite() {
        return Err(ApiError::invalid(&field, "must be a finite number"));
    }
    if v < p.min || v > p.max {
        return Err(ApiError::invalid(&field, format!("{v} is outside [{}, {}]", p.min, p.max)));
    }
    Ok(())
}

fn check_mapping(def: &scene::SceneDef, m: &Mapping, field: &str) -> ApiResult<()> {
    let mut rig = Rig::for_scene(def);
    rig.set_mapping(m.clone()).map_err(|e| ApiError::invalid(field, e.to_string()))
}

// ---- handlers -------------------------------------------------------------------------

use super::AppState;
use axum::extract::State;
use axum::Json;

/// Applies `change` to a copy of the store; on success persists it, swaps it in and
/// broadcasts the new view. On any error nothing changes.
fn commit(st: &AppState, change: impl FnOnce(&mut ParamsStore) -> ApiResult<()>) -> ApiResult<ParamsView> {
    let mut guard = st.params.write().unwrap();
    let mut next = guard.clone();
    change(&mut next)?;
    if let Some(path) = &st.config.params_file {
        next.save(path).map_err(|e| ApiError::internal(format!("could not persist parameters: {e}")))?;
    }
    *guard = next;
    let view = guard.view();
    drop(guard);
    let _ = st.params_tx.send(view.clone());
    Ok(view)
}

pub fn apply_patch(st: &AppState, patch: ParamsPatch) -> ApiResult<ParamsView> {
    commit(st, |s| s.patch(patch))
}

#[utoipa::path(get, path = "/api/params", responses((status = 200, body = ParamsView)))]
pub async fn get_params(State(st): State<AppState>) -> Json<ParamsView> {
    Json(st.params.read().unwrap().view())
}

#[utoipa::path(put, path = "/api/params", request_body = ParamsPut,
    responses((status = 200, body = ParamsView), (status = 422, body = super::error::ErrorBody)))]
pub async fn put_params(State(st): State<AppState>, body: super::json::JsonBody<ParamsPut>) -> ApiResult<Json<ParamsView>> {
    commit(&st, |s| s.put(body.0)).map(Json)
}

#[utoipa::path(patch, path = "/api/params", request_body = ParamsPatch,
    responses((status = 200, body = ParamsView), (status = 422, body = super::error::ErrorBody)))]
pub async fn patch_params(State(st): State<AppState>, body: super::json::JsonBody<ParamsPatch>) -> ApiResult<Json<ParamsView>> {
    apply_patch(&st, body.0).map(Json)
}
