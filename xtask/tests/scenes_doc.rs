//! `docs/scenes.md` is the one reference of the scene schema: every key of every section of [`xtask::scene::Scene`]
//! is documented there, and every key documented there exists. The keys of the serde structs are read by a
//! deserializer that records the field lists serde asks for, so adding a key without documenting it fails here.

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

/// Field lists by section path (`""` is the scene itself, `"membrane"` its `[membrane]` section).
type Fields = BTreeMap<String, Vec<&'static str>>;

#[derive(Debug)]
struct TraceError(String);

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TraceError {}

impl de::Error for TraceError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        TraceError(msg.to_string())
    }
}

/// A deserializer that produces a sample value of every type and records the fields of every struct it meets.
struct Tracer<'a> {
    fields: &'a RefCell<Fields>,
    path: String,
}

impl<'a> Tracer<'a> {
    fn child(&self, name: &str) -> Tracer<'a> {
        let path = if self.path.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.path)
        };
        Tracer {
            fields: self.fields,
            path,
        }
    }
}

struct StructAccess<'a> {
    tracer: Tracer<'a>,
    names: &'static [&'static str],
    next: usize,
}

impl<'de, 'a> MapAccess<'de> for StructAccess<'a> {
    type Error = TraceError;
    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, TraceError> {
        match self.names.get(self.next) {
            Some(name) => seed.deserialize((*name).into_deserializer()).map(Some),
            None => Ok(None),
        }
    }
    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, TraceError> {
        let name = self.names[self.next];
        self.next += 1;
        seed.deserialize(self.tracer.child(name))
    }
}

struct Elements<'a> {
    tracer: Tracer<'a>,
    left: usize,
}

impl<'de, 'a> SeqAccess<'de> for Elements<'a> {
    type Error = TraceError;
    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, TraceError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        let t = Tracer {
            fields: self.tracer.fields,
            path: self.tracer.path.clone(),
        };
        seed.deserialize(t).map(Some)
    }
}

impl<'de, 'a> de::Deserializer<'de> for Tracer<'a> {
    type Error = TraceError;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, TraceError> {
        Err(TraceError(format!(
            "`{}`: a self-describing type; the tracer cannot enumerate its keys",
            self.path
        )))
    }
    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_bool(false)
    }
    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_f64(0.5)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_f32(0.5)
    }
    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_u64(1)
    }
    fn deserialize_u32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_u32(1)
    }
    fn deserialize_i64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_i64(1)
    }
    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_str("sample")
    }
    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_str("sample")
    }
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_some(self)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, TraceError> {
        visitor.visit_seq(Elements {
            tracer: self,
            left: 1,
        })
    }
    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, TraceError> {
        visitor.visit_seq(Elements {
            tracer: self,
            left: len,
        })
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        names: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, TraceError> {
        self.fields
            .borrow_mut()
            .insert(self.path.clone(), names.to_vec());
        visitor.visit_map(StructAccess {
            tracer: self,
            names,
            next: 0,
        })
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, TraceError> {
        visitor.visit_enum(variants[0].into_deserializer())
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, TraceError> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        i8 i16 i32 i128 u8 u16 u128 char bytes byte_buf unit unit_struct tuple_struct map identifier ignored_any
    }
}

/// Every `section.key` of the scene structs (sections are the fields of [`xtask::scene::Scene`] that are
/// structs; a key whose value is itself a struct is listed with its own keys).
fn struct_keys() -> BTreeSet<String> {
    let fields = RefCell::new(Fields::new());
    xtask::scene::Scene::deserialize(Tracer {
        fields: &fields,
        path: String::new(),
    })
    .expect("the tracer builds a sample scene");
    let fields = fields.into_inner();
    let mut keys = BTreeSet::new();
    for (path, names) in &fields {
        if path.is_empty() {
            continue;
        }
        for name in names {
            let key = format!("{path}.{name}");
            // a key that is itself a section (a struct) is documented by its own keys
            if !fields.contains_key(&key) {
                keys.insert(key);
            }
        }
    }
    keys
}

/// Every `section.key` that `docs/scenes.md` documents: the first cell of each table row under a heading
/// `## [section]` (or `### [section.sub]`), written as `` `key` ``.
fn documented_keys(text: &str) -> BTreeSet<String> {
    let mut keys = BTreeSet::new();
    let mut section: Option<String> = None;
    for line in text.lines() {
        let t = line.trim();
        if let Some(h) = t.strip_prefix('#') {
            let h = h.trim_start_matches('#').trim();
            section = h
                .strip_prefix('[')
                .and_then(|r| r.split(']').next())
                .map(str::to_string);
            continue;
        }
        let (Some(sec), Some(row)) = (&section, t.strip_prefix('|')) else {
            continue;
        };
        let first = row.split('|').next().unwrap_or("").trim();
        if let Some(key) = first.strip_prefix('`').and_then(|k| k.strip_suffix('`')) {
            keys.insert(format!("{sec}.{key}"));
        }
    }
    keys
}

#[test]
fn every_scene_key_is_documented_and_every_documented_key_exists() {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/scenes.md");
    let text = std::fs::read_to_string(&doc_path).expect("docs/scenes.md exists");
    let code = struct_keys();
    let doc = documented_keys(&text);
    assert!(code.len() > 30, "the tracer found too few keys: {code:?}");
    let undocumented: Vec<_> = code.difference(&doc).collect();
    let unknown: Vec<_> = doc.difference(&code).collect();
    assert!(
        undocumented.is_empty(),
        "scene keys missing from docs/scenes.md: {undocumented:?}"
    );
    assert!(
        unknown.is_empty(),
        "docs/scenes.md documents keys the scene structs do not have: {unknown:?}"
    );
}

#[test]
fn the_documented_key_reader_sees_sections_and_keys() {
    let text = "## [membrane]\n| key | unit |\n|---|---|\n| `dppc_wt_percent` | wt% |\n### [sweep]\n| `alphas` | |\n\
                ## Output\n| `ignored` | |\n";
    let keys = documented_keys(text);
    let want: BTreeSet<String> = ["membrane.dppc_wt_percent", "sweep.alphas"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(keys, want);
}

#[test]
fn every_toml_example_in_the_schema_reference_parses() {
    let doc_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/scenes.md");
    let text = std::fs::read_to_string(&doc_path).expect("docs/scenes.md exists");
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```toml") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.push(current.take().unwrap_or_default()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    assert!(!blocks.is_empty(), "docs/scenes.md has TOML examples");
    for block in blocks {
        xtask::scene::parse(&block, "docs/scenes.md", std::path::PathBuf::from("."))
            .unwrap_or_else(|e| {
                panic!("a TOML example of docs/scenes.md does not parse: {e}\n{block}")
            });
    }
}
