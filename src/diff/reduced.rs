//! Controller files read as a stream: their entries — nearly all of a large file (each holds
//! its input polytopes and successors) — are reduced, as they are read, to their state,
//! automaton state and rank, with the hash of the whole record beside them; the rest (model,
//! automaton, cells, settings) is small and kept as JSON. So `pwac diff` of two controllers
//! holds neither file nor its parsed document, only a fraction of each.

use super::stream::hash_of;
use super::DiffError;
use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use std::fmt;

/// A controller document with its entries reduced.
#[derive(Debug, Default)]
pub struct Reduced {
    /// The document; each entry is `{state, q, rank, inputs: [], successors: []}` (still a
    /// valid entry of the typed document).
    pub doc: Value,
    /// The hash of each entry's full record, in the order of `doc.entries`.
    pub hashes: Vec<u64>,
}

/// Reads a controller file at `path` as a stream.
pub fn reduce_file(path: &str) -> Result<Reduced, DiffError> {
    let f = std::fs::File::open(path).map_err(|e| DiffError::Read {
        path: path.to_string(),
        reason: e.to_string(),
    })?;
    let mut de = serde_json::Deserializer::from_reader(std::io::BufReader::new(f));
    reduce(&mut de).map_err(|e| DiffError::Json {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

/// Reads a controller document already in memory.
pub fn reduce_slice(path: &str, bytes: &[u8]) -> Result<Reduced, DiffError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    reduce(&mut de).map_err(|e| DiffError::Json {
        path: path.to_string(),
        reason: e.to_string(),
    })
}

fn reduce<'de, D: Deserializer<'de>>(de: D) -> Result<Reduced, D::Error> {
    let mut out = Reduced::default();
    de.deserialize_any(Top { out: &mut out })?;
    Ok(out)
}

struct Top<'a> {
    out: &'a mut Reduced,
}

impl<'de> Visitor<'de> for Top<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a pwac-controller document")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut head = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            if k == "entries" {
                let mut list = Vec::new();
                map.next_value_seed(Entries {
                    list: &mut list,
                    hashes: &mut self.out.hashes,
                })?;
                head.insert(k, Value::Array(list));
            } else {
                let v: Value = map.next_value()?;
                head.insert(k, v);
            }
        }
        self.out.doc = Value::Object(head);
        Ok(())
    }
}

struct Entries<'a> {
    list: &'a mut Vec<Value>,
    hashes: &'a mut Vec<u64>,
}

impl<'de> DeserializeSeed<'de> for Entries<'_> {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, de: D) -> Result<(), D::Error> {
        de.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Entries<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("an array of entries")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        while let Some(e) = seq.next_element::<Value>()? {
            self.hashes.push(hash_of(&e));
            let mut small = Map::new();
            for k in ["state", "q", "rank"] {
                if let Some(v) = e.get(k) {
                    small.insert(k.to_string(), v.clone());
                }
            }
            small.insert("inputs".into(), Value::Array(Vec::new()));
            small.insert("successors".into(), Value::Array(Vec::new()));
            self.list.push(Value::Object(small));
        }
        Ok(())
    }
}
