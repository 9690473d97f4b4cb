//! Built components shared between cases by content: the cases of a study that leave a
//! component's data unchanged share its pre-processed tables instead of building them again.

use std::sync::{Arc, Mutex};

use crate::model::oleo::{OleoModel, OleoParams, OrificeKey, SharedCurves, SpringCurve, SpringKey};
use crate::model::runway::profile::{BuiltProfile, RandomProfile};
use crate::model::tyre::{TyreModel, TyreParams};
use crate::table::Table1;

use super::{CatalogueKey, Channel, Model};

/// Entries kept per kind (most recent first); a study that samples a component's data
/// builds it every case anyway, so the cache stays small.
const KEEP: usize = 16;

/// A cache of built oleos and tyres keyed by their parameters.
#[derive(Debug, Default)]
pub struct ComponentCache {
    oleos: Mutex<Vec<(OleoParams, Arc<OleoModel>)>>,
    springs: Mutex<Vec<(SpringKey, Arc<SpringCurve>)>>,
    orifices: Mutex<Vec<(OrificeKey, Arc<Table1>)>>,
    tyres: Mutex<Vec<(TyreParams, Arc<TyreModel>)>>,
    catalogues: Mutex<Vec<(CatalogueKey, Arc<[Channel]>)>>,
}

fn get_or_build<P: PartialEq + Clone, M>(list: &Mutex<Vec<(P, Arc<M>)>>, p: &P, build: impl FnOnce(&P) -> M) -> Arc<M> {
    if let Some(m) = list.lock().expect("cache lock").iter().find(|(q, _)| q == p).map(|(_, m)| m.clone()) {
        return m;
    }
    let m = Arc::new(build(p));
    let mut l = list.lock().expect("cache lock");
    l.insert(0, (p.clone(), m.clone()));
    l.truncate(KEEP);
    m
}

fn remember<K, V>(list: &Mutex<Vec<(K, V)>>, k: K, v: V) {
    let mut l = list.lock().expect("cache lock");
    l.insert(0, (k, v));
    l.truncate(KEEP);
}

impl ComponentCache {
    /// The built oleo of these parameters; a new one reuses the spring curve and the
    /// orifice table of earlier struts with the same gas, pneumatic area and stroke, and
    /// the same metering pin, oil and hydraulic area (a study sampling C_d builds neither).
    pub fn oleo(&self, p: &OleoParams) -> Arc<OleoModel> {
        get_or_build(&self.oleos, p, |p| {
            let (Some(sk), Some(ok)) = (OleoModel::spring_key(p), OleoModel::orifice_key(p)) else { return OleoModel::build(p) };
            let spring = self.springs.lock().expect("cache lock").iter().find(|(k, _)| *k == sk).map(|(_, c)| c.clone());
            let orifice = self.orifices.lock().expect("cache lock").iter().find(|(k, _)| *k == ok).map(|(_, c)| c.clone());
            let (new_spring, new_orifice) = (spring.is_none(), orifice.is_none());
            let m = OleoModel::build_sharing(p, SharedCurves { spring, orifice });
            if new_spring {
                remember(&self.springs, sk, m.spring_curve());
            }
            if new_orifice {
                if let Some(c) = m.orifice_curve() {
                    remember(&self.orifices, ok, c);
                }
            }
            m
        })
    }

    pub fn tyre(&self, p: &TyreParams) -> Arc<TyreModel> {
        get_or_build(&self.tyres, p, TyreModel::build)
    }

    /// The channel catalogue of `m`, shared with the earlier models of its shape: a case
    /// that changes only numbers does not name its hundred-odd channels again (their
    /// formatting and allocations were 3 % of a vertical-drop study case).
    pub fn catalogue(&self, m: &Model) -> Arc<[Channel]> {
        if let Some(c) = self.catalogues.lock().expect("cache lock").iter().find(|(k, _)| m.has_catalogue_key(k)).map(|(_, c)| c.clone()) {
            return c;
        }
        let c = m.catalogue();
        remember(&self.catalogues, m.catalogue_key(), c.clone());
        c
    }
}

/// Random runway profiles built once and shared by the configurations read from one
/// resolved document (a study's cases): the same data give the same profile, bit for bit,
/// so a case that only changes the speed or the mass does not synthesise its 65 536
/// samples again.
#[derive(Debug, Default)]
pub struct ProfileMemo(Mutex<Vec<(RandomProfile, Arc<BuiltProfile>)>>);

impl ProfileMemo {
    /// The built profile of `r`, from the memo or built now.
    pub fn random(&self, r: &RandomProfile) -> Arc<BuiltProfile> {
        get_or_build(&self.0, r, RandomProfile::built)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::runway::profile::tests::class_b;

    /// The same data gives the same built component; other data another.
    #[test]
    fn shares_by_content() {
        let c = ComponentCache::default();
        let p = OleoParams::Physical(crate::model::oleo::tests::reference_oleo());
        let a = c.oleo(&p);
        assert!(Arc::ptr_eq(&a, &c.oleo(&p.clone())));
        let OleoParams::Physical(mut q) = p else { unreachable!() };
        q.discharge_coefficient = 0.7;
        let b = c.oleo(&OleoParams::Physical(q.clone()));
        assert!(!Arc::ptr_eq(&a, &b));
        // Another orifice, the same gas: the spring curve is shared, and exactly what a
        // fresh build gives.
        assert!(Arc::ptr_eq(&a.spring_curve(), &b.spring_curve()));
        assert!(Arc::ptr_eq(&a.orifice_curve().unwrap(), &b.orifice_curve().unwrap()));
        let fresh = OleoModel::build(&OleoParams::Physical(q.clone()));
        assert_eq!(b.forces(0.1, 3.0, 0.0).damping, fresh.forces(0.1, 3.0, 0.0).damping);
        assert_eq!(*b.spring_curve(), *OleoModel::build(&OleoParams::Physical(q)).spring_curve());
    }

    /// The memo gives the profile it built before for the same data (one allocation, the
    /// same bits as a fresh build), another for another seed, and keeps the last sixteen.
    #[test]
    fn memo_shares_a_profile_by_its_data() {
        let m = ProfileMemo::default();
        let a = m.random(&class_b());
        assert!(Arc::ptr_eq(&a, &m.random(&class_b())));
        assert_eq!(*a, class_b().built());
        let other = m.random(&RandomProfile { seed: 8, ..class_b() });
        assert!(!Arc::ptr_eq(&a, &other) && *a != *other);
        for seed in 9..25 {
            m.random(&RandomProfile { seed, ..class_b() });
        }
        assert!(!Arc::ptr_eq(&a, &m.random(&class_b())), "the oldest is let go");
    }
}
