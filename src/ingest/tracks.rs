//! Deciding which Tracker track is the sprung and which the unsprung mass.
//!
//! A single track is the sprung mass. With several, explicit names from the caller win;
//! otherwise the names decide: `sprung`, `body`, `carroceria` or a default `… A` name
//! (`mass A`, `massa A`, `masa A`, `Masse A`, `masse A`) mean sprung; `unsprung`,
//! `wheel`, `roda`, `rueda`, `tire`/`tyre`, `pneu` or a default `… B` name mean unsprung.

use super::error::IngestError;
use super::layout::Track;
use super::options::TrackSelection;

/// Indices into the layout's tracks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    pub sprung: usize,
    pub unsprung: Option<usize>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Sprung,
    Unsprung,
}

const SPRUNG_WORDS: &[&str] = &["sprung", "body", "carroceria", "carroçaria"];
const UNSPRUNG_WORDS: &[&str] = &["unsprung", "wheel", "roda", "rueda", "tire", "tyre", "pneu"];
/// Localised base of Tracker's default point-mass names.
const DEFAULT_BASES: &[&str] = &["mass", "massa", "masa", "masse"];

/// The form of a track name that [`same_track_name`] compares.
pub fn canonical_track_name(name: &str) -> String {
    name.trim().replace('_', " ").to_lowercase()
}

/// Track names compare equal ignoring case, outer spaces, and `_` versus space.
pub fn same_track_name(a: &str, b: &str) -> bool {
    canonical_track_name(a) == canonical_track_name(b)
}

fn role_of(name: &str) -> Option<Role> {
    let name = canonical_track_name(name);
    let words: Vec<&str> = name
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    let has = |list: &[&str]| words.iter().any(|w| list.iter().any(|k| w.starts_with(k)));
    if has(UNSPRUNG_WORDS) {
        return Some(Role::Unsprung);
    }
    if has(SPRUNG_WORDS) {
        return Some(Role::Sprung);
    }
    match words.as_slice() {
        [base, "a"] if DEFAULT_BASES.contains(base) => Some(Role::Sprung),
        [base, "b"] if DEFAULT_BASES.contains(base) => Some(Role::Unsprung),
        _ => None,
    }
}

fn names(tracks: &[Track]) -> Vec<String> {
    tracks.iter().map(|t| t.name.clone()).collect()
}

fn find(tracks: &[Track], requested: &str) -> Result<usize, IngestError> {
    tracks
        .iter()
        .position(|t| same_track_name(&t.name, requested))
        .ok_or_else(|| IngestError::UnknownTrack {
            requested: requested.to_owned(),
            available: names(tracks),
        })
}

/// The only track with `role`, leaving out `except`.
fn unique_with(tracks: &[Track], role: Role, except: Option<usize>) -> Option<usize> {
    let mut found =
        (0..tracks.len()).filter(|&i| Some(i) != except && role_of(&tracks[i].name) == Some(role));
    let first = found.next()?;
    found.next().is_none().then_some(first)
}

/// Applies the caller's selection, or the naming rules, to the tracks found.
/// `tracks` must not be empty.
pub fn select(tracks: &[Track], wanted: &TrackSelection) -> Result<Selection, IngestError> {
    let unsprung_wanted = wanted
        .unsprung
        .as_deref()
        .map(|n| find(tracks, n))
        .transpose()?;
    let sprung = match wanted.sprung.as_deref() {
        Some(name) => find(tracks, name)?,
        None => auto_sprung(tracks, unsprung_wanted)?,
    };
    let unsprung = unsprung_wanted.or_else(|| unique_with(tracks, Role::Unsprung, Some(sprung)));
    let mut warnings = Vec::new();
    if tracks.len() == 1 && role_of(&tracks[0].name) == Some(Role::Unsprung) {
        warnings.push(format!(
            "the only track, `{}`, is named like the wheel but was used as the sprung mass",
            tracks[0].name
        ));
    }
    for (i, track) in tracks.iter().enumerate() {
        if i != sprung && Some(i) != unsprung {
            warnings.push(format!("track `{}` was not used", track.name));
        }
    }
    Ok(Selection {
        sprung,
        unsprung,
        warnings,
    })
}

fn auto_sprung(tracks: &[Track], unsprung: Option<usize>) -> Result<usize, IngestError> {
    let others: Vec<usize> = (0..tracks.len()).filter(|&i| Some(i) != unsprung).collect();
    if let [only] = others.as_slice() {
        return Ok(*only);
    }
    if let Some(i) = unique_with(tracks, Role::Sprung, unsprung) {
        return Ok(i);
    }
    let wheel = unsprung.or_else(|| unique_with(tracks, Role::Unsprung, None));
    match (tracks.len(), wheel) {
        (2, Some(w)) => Ok(1 - w),
        _ => Err(IngestError::AmbiguousTracks {
            available: names(tracks),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tracks(names: &[&str]) -> Vec<Track> {
        names
            .iter()
            .map(|n| Track {
                name: n.to_string(),
                columns: vec![0],
            })
            .collect()
    }

    fn auto(names: &[&str]) -> Result<(usize, Option<usize>), IngestError> {
        select(&tracks(names), &TrackSelection::default()).map(|s| (s.sprung, s.unsprung))
    }

    #[test]
    fn a_single_track_is_the_sprung_mass() {
        assert_eq!(auto(&["roda"]).unwrap(), (0, None));
        assert_eq!(auto(&["whatever"]).unwrap(), (0, None));
    }

    #[test]
    fn recognises_localised_default_names() {
        for (a, b) in [
            ("mass A", "mass B"),
            ("massa_A", "massa_B"),
            ("Masse B", "Masse A"),
        ] {
            let (s, u) = auto(&[a, b]).unwrap();
            assert!(tracks(&[a, b])[s].name.ends_with('A'), "{a} {b}");
            assert_eq!(u, Some(1 - s));
        }
        assert_eq!(auto(&["masa B", "masa A"]).unwrap(), (1, Some(0)));
        assert_eq!(auto(&["masse A", "cm"]).unwrap(), (0, None));
    }

    #[test]
    fn recognises_renamed_tracks() {
        assert_eq!(auto(&["unsprung", "sprung"]).unwrap(), (1, Some(0)));
        assert_eq!(auto(&["roda", "carroceria"]).unwrap(), (1, Some(0)));
        assert_eq!(auto(&["Body", "Wheel hub"]).unwrap(), (0, Some(1)));
        assert_eq!(auto(&["pneu", "marker"]).unwrap(), (1, Some(0)));
    }

    #[test]
    fn refuses_to_guess_between_unrecognised_tracks() {
        let e = auto(&["left", "right"]).unwrap_err();
        assert_eq!(e.code(), "ambiguous_tracks");
    }

    #[test]
    fn explicit_names_override_the_rules() {
        let wanted = TrackSelection {
            sprung: Some("mass_B".into()),
            unsprung: Some("mass A".into()),
        };
        let s = select(&tracks(&["mass A", "mass B"]), &wanted).unwrap();
        assert_eq!((s.sprung, s.unsprung), (1, Some(0)));
    }

    #[test]
    fn an_explicit_unsprung_track_leaves_the_other_as_sprung() {
        let wanted = TrackSelection {
            sprung: None,
            unsprung: Some("left".into()),
        };
        let s = select(&tracks(&["left", "right"]), &wanted).unwrap();
        assert_eq!((s.sprung, s.unsprung), (1, Some(0)));
    }

    #[test]
    fn rejects_an_unknown_track_name_listing_the_names() {
        let wanted = TrackSelection {
            sprung: Some("chassis".into()),
            unsprung: None,
        };
        let e = select(&tracks(&["mass A", "mass B"]), &wanted).unwrap_err();
        assert_eq!(
            e,
            IngestError::UnknownTrack {
                requested: "chassis".into(),
                available: vec!["mass A".into(), "mass B".into()]
            }
        );
    }
}
