//! Method ids on the command line: parsing `--methods`, did-you-mean for
//! typos, which studies an id applies to, and the `study list` table.

use serde::{Deserialize, Serialize};

use crate::{Config, Study, StudyError};

/// Which catalog a method comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodKind {
    /// `ode::Catalog` (y' = f(t, y)).
    FirstOrder,
    /// `ode::mechanical::catalog()` (x'' = M⁻¹F).
    Mechanical,
}

/// One row of `study list`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MethodInfo {
    /// Id.
    pub id: String,
    /// Family (`Explicit`, `Implicit`, `Adaptive`, …, or `second order`).
    pub family: String,
    /// Catalog.
    pub kind: MethodKind,
    /// Classical order.
    pub order: u32,
    /// Has an adaptive (error-controlled) form.
    pub adaptive: bool,
    /// Solves equations in the new state.
    pub implicit: bool,
    /// The studies that run it.
    pub studies: Vec<String>,
}

/// Every method of the configuration's catalogs.
pub fn list(cfg: &Config) -> Vec<MethodInfo> {
    let mut out = Vec::new();
    let studies = |k: MethodKind| -> Vec<String> {
        Study::EACH
            .iter()
            .filter(|s| s.applies_to(k))
            .map(|s| s.id().to_string())
            .collect()
    };
    for e in cfg.catalog.entries() {
        let (order, implicit) = (e.build)(1)
            .map(|m| (m.order(), m.is_implicit()))
            .unwrap_or((0, false));
        out.push(MethodInfo {
            id: e.id.clone(),
            family: format!("{:?}", e.family),
            kind: MethodKind::FirstOrder,
            order,
            adaptive: cfg.catalog.is_adaptive(&e.id),
            implicit,
            studies: studies(MethodKind::FirstOrder),
        });
    }
    for e in &cfg.mechanical {
        let implicit = (e.build)(1).map(|m| m.is_implicit()).unwrap_or(false);
        out.push(MethodInfo {
            id: e.id.to_string(),
            family: "second order".into(),
            kind: MethodKind::Mechanical,
            order: e.order,
            adaptive: false,
            implicit,
            studies: studies(MethodKind::Mechanical),
        });
    }
    out
}

/// `study list` as a text table.
pub fn list_table(cfg: &Config) -> String {
    let rows = list(cfg);
    let w = rows.iter().map(|r| r.id.len()).max().unwrap_or(2).max(2);
    let mut s = format!(
        "{:<w$}  {:<12}  {:>5}  {:<8}  {:<8}  studies\n",
        "id", "family", "order", "adaptive", "implicit"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<w$}  {:<12}  {:>5}  {:<8}  {:<8}  {}\n",
            r.id,
            r.family,
            r.order,
            if r.adaptive { "yes" } else { "no" },
            if r.implicit { "yes" } else { "no" },
            r.studies.join(", ")
        ));
    }
    s
}

/// Levenshtein distance (ids are short).
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest valid id, if it is close enough to be a typo (at most a
/// third of the id's length away, or a prefix of it).
pub fn suggest<'a>(id: &str, valid: &'a [String]) -> Option<&'a str> {
    let best = valid
        .iter()
        .map(|v| (distance(id, v), v.as_str()))
        .min_by_key(|(d, v)| (*d, v.len()))?;
    let prefix = valid
        .iter()
        .find(|v| v.starts_with(id) || id.starts_with(v.as_str()));
    if best.0 <= (id.chars().count() / 3).max(1) {
        Some(best.1)
    } else {
        prefix.map(String::as_str)
    }
}

/// Split a `--methods` value at commas and trim each id; empty ids are an
/// error.
pub fn parse_list(raw: &str) -> Result<Vec<String>, StudyError> {
    let ids: Vec<String> = raw.split(',').map(|s| s.trim().to_string()).collect();
    if ids.iter().any(String::is_empty) {
        return Err(StudyError::BadMethods(format!(
            "{raw:?} has an empty id (ids and problem names are separated by commas)"
        )));
    }
    Ok(ids)
}

/// Check `ids` against the catalogs of `cfg` and the studies to run:
/// unknown ids are errors with a suggestion and the valid list, and an id
/// none of `studies` runs is an error naming the studies that do.
pub fn validate(cfg: &Config, ids: &[String], studies: &[Study]) -> Result<(), StudyError> {
    let first: Vec<String> = cfg.catalog.ids().map(String::from).collect();
    let mech: Vec<String> = cfg.mechanical.iter().map(|e| e.id.to_string()).collect();
    let valid: Vec<String> = first.iter().chain(&mech).cloned().collect();
    for id in ids {
        let kind = if first.contains(id) {
            MethodKind::FirstOrder
        } else if mech.contains(id) {
            MethodKind::Mechanical
        } else {
            return Err(StudyError::UnknownMethod {
                id: id.clone(),
                suggestion: suggest(id, &valid).map(String::from),
                valid: valid.clone(),
            });
        };
        if !studies.iter().any(|s| s.applies_to(kind)) {
            let applies: Vec<String> = Study::EACH
                .iter()
                .filter(|s| s.applies_to(kind))
                .map(|s| s.command().to_string())
                .collect();
            return Err(StudyError::NotApplicable {
                id: id.clone(),
                studies: studies.iter().map(|s| s.command().to_string()).collect(),
                applies_to: applies,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typos_get_the_nearest_id() {
        let valid: Vec<String> = ["rk4", "dopri5", "dop853", "backward_euler"]
            .map(String::from)
            .to_vec();
        assert_eq!(suggest("dopri55", &valid), Some("dopri5"));
        assert_eq!(suggest("backward_eular", &valid), Some("backward_euler"));
        assert_eq!(suggest("rk", &valid), Some("rk4"));
        assert_eq!(suggest("newmark_beta_gamma", &valid), None);
        assert_eq!(distance("kitten", "sitting"), 3);
    }

    #[test]
    fn ids_are_trimmed_and_empty_ids_rejected() {
        assert_eq!(parse_list("rk4, dopri5 ").unwrap(), vec!["rk4", "dopri5"]);
        assert!(parse_list("rk4,,dopri5").is_err());
    }
}
