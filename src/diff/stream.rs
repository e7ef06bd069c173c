//! Abstractions read as a stream: `pwac diff` of two large abstraction files keeps, per state,
//! its name (interned once for both files), its group and two hashes (of its polytope and of
//! its whole record), and per transition its ends and the hash of its input set — not the
//! parsed documents, which cost about 30 times the file's size. Everything else of the head
//! (system, orders, settings) is small and kept as JSON.

use super::{DiffError, Name};
use crate::document::fnv1a;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::collections::{BTreeMap, HashMap};
use std::fmt;

/// Names interned for both sides of a comparison (states and groups).
#[derive(Debug, Default)]
pub struct Names {
    ids: HashMap<Name, u32>,
    names: Vec<Name>,
}

impl Names {
    /// The id of `name`, new or known.
    pub fn id(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.ids.get(name) {
            return i;
        }
        let i = self.names.len() as u32;
        let shared: Name = name.into();
        self.names.push(shared.clone());
        self.ids.insert(shared, i);
        i
    }

    /// The name of an id.
    pub fn name(&self, id: u32) -> &str {
        self.names.get(id as usize).map_or("?", |n| n)
    }

    /// The shared name of an id.
    pub fn shared(&self, id: u32) -> Name {
        self.names
            .get(id as usize)
            .cloned()
            .unwrap_or_else(|| "?".into())
    }
}

/// A state of one side, reduced to what the comparison needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateSum {
    /// Its group `MODE{R1,…}` (interned).
    pub group: u32,
    /// Hash of its mode, labels and polytope (its vertices, quantised and sorted).
    pub geometry: u64,
    /// Hash of the whole record.
    pub record: u64,
}

/// One abstraction file, reduced.
#[derive(Debug, Default)]
pub struct Summary {
    /// Every top-level field but `states` and `transitions`.
    pub head: Value,
    /// States by interned name.
    pub states: BTreeMap<u32, StateSum>,
    /// Transitions by interned ends: the hash of the input set.
    pub transitions: HashMap<(u32, u32), u64>,
}

/// How one state record is reduced: its name, group and geometry key (from
/// `abstraction.rs`, so that both readers agree).
pub type StateKey = fn(&Value) -> Option<(String, String, Vec<i64>)>;

/// Reads an abstraction document from `de`, reducing states with `key`.
pub fn summarise<'de, D: Deserializer<'de>>(
    de: D,
    names: &mut Names,
    key: StateKey,
) -> Result<Summary, D::Error> {
    let mut out = Summary::default();
    de.deserialize_map(Top {
        names,
        key,
        out: &mut out,
    })?;
    Ok(out)
}

/// Reads the file at `path` as a stream.
pub fn summarise_file(path: &str, names: &mut Names, key: StateKey) -> Result<Summary, DiffError> {
    let f = std::fs::File::open(path).map_err(|e| DiffError::Read {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    let mut de = serde_json::Deserializer::from_reader(std::io::BufReader::new(f));
    summarise(&mut de, names, key).map_err(|e| DiffError::Json {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

/// Reads bytes already in memory.
pub fn summarise_slice(
    path: &str,
    bytes: &[u8],
    names: &mut Names,
    key: StateKey,
) -> Result<Summary, DiffError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    summarise(&mut de, names, key).map_err(|e| DiffError::Json {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

/// The hash of a JSON value (its compact text, keys sorted).
pub fn hash_of(v: &Value) -> u64 {
    fnv1a(v.to_string().bytes())
}

struct Top<'a> {
    names: &'a mut Names,
    key: StateKey,
    out: &'a mut Summary,
}

impl<'de> Visitor<'de> for Top<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a pwac-abstraction document")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut head = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            match k.as_str() {
                "states" => map.next_value_seed(States {
                    names: self.names,
                    key: self.key,
                    out: &mut self.out.states,
                })?,
                "transitions" => map.next_value_seed(Transitions {
                    names: self.names,
                    out: &mut self.out.transitions,
                })?,
                _ => {
                    let v: Value = map.next_value()?;
                    head.insert(k, v);
                }
            }
        }
        self.out.head = Value::Object(head);
        Ok(())
    }
}

struct States<'a> {
    names: &'a mut Names,
    key: StateKey,
    out: &'a mut BTreeMap<u32, StateSum>,
}

impl<'de> DeserializeSeed<'de> for States<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, de: D) -> Result<(), D::Error> {
        de.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for States<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of states")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(s) = seq.next_element::<Value>()? {
            let Some((name, group, geometry)) = (self.key)(&s) else {
                return Err(serde::de::Error::custom(
                    "a state has neither `name` nor `id`",
                ));
            };
            let geometry = fnv1a(geometry.iter().flat_map(|x| x.to_le_bytes()));
            let sum = StateSum {
                group: self.names.id(&group),
                geometry,
                record: hash_of(&s),
            };
            let id = self.names.id(&name);
            self.out.insert(id, sum);
        }
        Ok(())
    }
}

struct Transitions<'a> {
    names: &'a mut Names,
    out: &'a mut HashMap<(u32, u32), u64>,
}

impl<'de> DeserializeSeed<'de> for Transitions<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, de: D) -> Result<(), D::Error> {
        de.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for Transitions<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of transitions")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(t) = seq.next_element::<Value>()? {
            let end = |k: &str| {
                t.get(k)
                    .and_then(super::state_ref)
                    .ok_or_else(|| serde::de::Error::custom(format!("a transition has no `{k}`")))
            };
            let (from, to) = (end("from")?, end("to")?);
            let inputs = hash_of(t.get("inputs").unwrap_or(&Value::Null));
            let ends = (self.names.id(&from), self.names.id(&to));
            self.out.insert(ends, inputs);
        }
        Ok(())
    }
}
