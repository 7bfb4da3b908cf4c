//! The datasets a forecast flies through: the newest registered one covering the glider, loaded
//! once per server and kept; still water and a deep ocean where none covers it.

use super::error::{EngineError, EngineResult};
use crate::env::DatasetKind;
use crate::env::analytic::{DeepOcean, UniformCurrent};
use crate::env::grid::bathymetry::GridBathymetry;
use crate::env::netcdf::bathymetry::load_bathymetry;
use crate::env::netcdf::currents::Window;
use crate::env::netcdf::product::{FileCurrents, load_current_field};
use crate::env::{Bathymetry, Current, CurrentField};
use crate::geo::GeoPoint;
use crate::service::AppState;
use crate::store::datasets::DatasetRow;
use std::path::PathBuf;
use std::sync::Arc;

/// A dataset loaded into memory.
pub(crate) enum Loaded {
    Currents(FileCurrents),
    Bathymetry(GridBathymetry),
}

/// Still water and deep ocean where no dataset covers the glider.
static STILL_WATER: UniformCurrent = UniformCurrent(Current::ZERO);

/// The loaded datasets as the core's fields.
pub(super) fn environment<'a>(
    currents: Option<&'a Loaded>,
    bathymetry: Option<&'a Loaded>,
) -> (&'a dyn CurrentField, &'a dyn Bathymetry) {
    let field: &dyn CurrentField = match currents {
        Some(Loaded::Currents(f)) => f,
        _ => &STILL_WATER,
    };
    let seabed: &dyn Bathymetry = match bathymetry {
        Some(Loaded::Bathymetry(b)) => b,
        _ => &DeepOcean,
    };
    (field, seabed)
}

impl AppState {
    /// The seabed at `position` in the newest bathymetry dataset covering it (for checking
    /// waypoints outside a forecast), or `None` where none does.
    pub(crate) async fn sounding(
        &self,
        time_s: f64,
        position: GeoPoint,
    ) -> EngineResult<Option<crate::mission::seabed::Sounding>> {
        let Some((row, loaded)) = self
            .dataset(DatasetKind::Bathymetry, time_s, position)
            .await?
        else {
            return Ok(None);
        };
        let (_, seabed) = environment(None, Some(&loaded));
        Ok(seabed
            .seabed_depth_m(position)
            .map(|depth_m| crate::mission::seabed::Sounding {
                depth_m,
                source: format!("bathymetry dataset `{}`", row.name),
            }))
    }

    /// The newest registered dataset of `kind` covering the point and time, loaded. A dataset
    /// that cannot be loaded (its file gone or broken) is marked failed, with the reason, and
    /// the next newest is used, down to none (still water, deep ocean).
    /// The newest currents and bathymetry covering a fix, each with its row.
    pub(super) async fn datasets_at(
        &self,
        fix: &crate::supervision::Fix,
    ) -> EngineResult<(
        Option<(DatasetRow, Arc<Loaded>)>,
        Option<(DatasetRow, Arc<Loaded>)>,
    )> {
        Ok((
            self.dataset(DatasetKind::Currents, fix.time_s, fix.position)
                .await?,
            self.dataset(DatasetKind::Bathymetry, fix.time_s, fix.position)
                .await?,
        ))
    }

    pub(super) async fn dataset(
        &self,
        kind: DatasetKind,
        time_s: f64,
        position: GeoPoint,
    ) -> EngineResult<Option<(DatasetRow, Arc<Loaded>)>> {
        for _ in 0..8 {
            let Some(row) = self
                .store
                .newest_dataset_covering(kind, time_s, position.lat_deg, position.lon_deg)
                .await?
            else {
                return Ok(None);
            };
            match self.load_dataset(&row).await? {
                Ok(loaded) => return Ok(Some((row, loaded))),
                Err(e) => {
                    tracing::error!(dataset = %row.id, name = %row.name, error = %e, "dataset cannot be loaded: marked failed");
                    self.store
                        .dataset_failed(&row.id, &format!("cannot be loaded: {e}"))
                        .await?;
                }
            }
        }
        Ok(None)
    }

    /// A registered dataset by id, loaded (a planning flies through the datasets it was given
    /// when it was created, whichever is newest since). `Err` inside when it cannot be loaded.
    pub(super) async fn dataset_by_id(
        &self,
        id: &str,
    ) -> EngineResult<Result<(DatasetRow, Arc<Loaded>), String>> {
        let Some(row) = self.store.dataset(id).await? else {
            return Ok(Err(format!("there is no dataset {id}")));
        };
        Ok(self.load_dataset(&row).await?.map(|l| (row, l)))
    }

    /// A dataset's data, from this server's cache or read from its file (and kept).
    async fn load_dataset(&self, row: &DatasetRow) -> EngineResult<Result<Arc<Loaded>, String>> {
        if let Some(loaded) = self.engine.cached(&row.id) {
            return Ok(Ok(loaded));
        }
        let path = PathBuf::from(row.local_path.clone().unwrap_or_else(|| row.source.clone()));
        let r = row.clone();
        let loaded = tokio::task::spawn_blocking(move || -> Result<Loaded, String> {
            match r.kind {
                DatasetKind::Currents => load_current_field(
                    &[path],
                    r.east_var.as_deref(),
                    r.north_var.as_deref(),
                    Window {
                        region: None,
                        time: None,
                    },
                )
                .map(|(f, _)| Loaded::Currents(f))
                .map_err(|e| e.to_string()),
                DatasetKind::Bathymetry => load_bathymetry(&path, r.variable.as_deref(), None)
                    .map(|(b, _)| Loaded::Bathymetry(b))
                    .map_err(|e| e.to_string()),
            }
        })
        .await
        .map_err(|e| EngineError::Internal(e.to_string()))?;
        Ok(loaded.map(|loaded| {
            let loaded = Arc::new(loaded);
            self.engine.keep(&row.id, loaded.clone());
            loaded
        }))
    }
}
