//! A small JSON scanner that finds, for each feature of a GeoJSON
//! FeatureCollection, the byte offsets of the text a structural error should
//! point at (the feature, its `geometry`, its `properties.id`, `startid`,
//! `endid` and each `properties.metadata.<key>`). serde_json's `Value` keeps no
//! positions, so errors found after parsing are located with this (docs/design.md §3:
//! every error names file, line and column).
//!
//! It assumes the text is valid JSON (it runs after serde_json accepted it) and
//! compares keys in their raw, unescaped spelling.

/// Offsets (bytes) of the interesting parts of one feature.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct FeatureMarks {
    /// The feature's opening `{`.
    pub start: usize,
    pub geometry: Option<usize>,
    pub properties: Option<usize>,
    pub id: Option<usize>,
    pub startid: Option<usize>,
    pub endid: Option<usize>,
    /// `(key, offset)` for every key directly inside `properties.metadata`.
    pub metadata: Vec<(String, usize)>,
}

impl FeatureMarks {
    /// Best offset for an error about this feature: its id if found, else its start.
    pub fn id_or_start(&self) -> usize {
        self.id.unwrap_or(self.start)
    }

    pub fn metadata_key_or_id(&self, key: &str) -> usize {
        self.metadata
            .iter()
            .find(|(k, _)| k == key)
            .map_or_else(|| self.id_or_start(), |(_, o)| *o)
    }
}

enum Frame {
    Object { key: Option<String> },
    Array { index: usize },
}

/// Marks for each element of the top-level `features` array, in order.
pub(crate) fn locate_features(text: &str) -> Vec<FeatureMarks> {
    let bytes = text.as_bytes();
    let mut stack: Vec<Frame> = Vec::new();
    let mut marks: Vec<FeatureMarks> = Vec::new();
    // Inside an object, whether the next string is a key.
    let mut expecting_key = false;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'{' => {
                if in_features_array(&stack) {
                    marks.push(FeatureMarks {
                        start: i,
                        ..FeatureMarks::default()
                    });
                }
                stack.push(Frame::Object { key: None });
                expecting_key = true;
            }
            b'[' => {
                stack.push(Frame::Array { index: 0 });
                expecting_key = false;
            }
            b'}' | b']' => {
                stack.pop();
                expecting_key = false;
            }
            b',' => match stack.last_mut() {
                Some(Frame::Array { index }) => *index += 1,
                Some(Frame::Object { .. }) => expecting_key = true,
                None => {}
            },
            b':' => expecting_key = false,
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    // Skip the escaped character so `\"` does not end the string.
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let end = i.min(bytes.len());
                if expecting_key {
                    let key = text.get(start + 1..end).unwrap_or_default().to_owned();
                    record_key(&stack, &mut marks, &key, start);
                    if let Some(Frame::Object { key: k }) = stack.last_mut() {
                        *k = Some(key);
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    marks
}

fn key_of(frame: &Frame) -> Option<&str> {
    match frame {
        Frame::Object { key } => key.as_deref(),
        Frame::Array { .. } => None,
    }
}

/// Stack is `[root object (key = features), array]`.
fn in_features_array(stack: &[Frame]) -> bool {
    stack.len() == 2
        && key_of(&stack[0]) == Some("features")
        && matches!(stack[1], Frame::Array { .. })
}

fn record_key(stack: &[Frame], marks: &mut [FeatureMarks], key: &str, offset: usize) {
    if stack.len() < 3 || !in_features_array(&stack[..2]) {
        return;
    }
    let Some(m) = marks.last_mut() else { return };
    match stack.len() {
        3 => match key {
            "geometry" => m.geometry = Some(offset),
            "properties" => m.properties = Some(offset),
            _ => {}
        },
        4 if key_of(&stack[2]) == Some("properties") => match key {
            "id" => m.id = Some(offset),
            "startid" => m.startid = Some(offset),
            "endid" => m.endid = Some(offset),
            _ => {}
        },
        5 if key_of(&stack[2]) == Some("properties") && key_of(&stack[3]) == Some("metadata") => {
            m.metadata.push((key.to_owned(), offset));
        }
        _ => {}
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // Tests: a broken fixture should fail loudly.
mod tests {
    use super::*;

    fn line_of(text: &str, offset: usize) -> usize {
        text[..offset].matches('\n').count() + 1
    }

    #[test]
    fn finds_ids_on_their_lines() {
        let text = r#"{
  "type": "FeatureCollection",
  "name": "with \"quotes\" and {braces}",
  "features": [
    { "type": "Feature",
      "properties": { "id": 1, "note": "x,y" },
      "geometry": { "type": "Point", "coordinates": [0, 0] } },
    { "type": "Feature",
      "geometry": { "type": "LineString", "coordinates": [[0, 0], [1, 0]] },
      "properties": {
        "metadata": { "nested": { "id": 99 }, "environment": "indoor" },
        "id": 2,
        "startid": 1,
        "endid": 1
      } }
  ]
}"#;
        let marks = locate_features(text);
        assert_eq!(marks.len(), 2);
        assert_eq!(line_of(text, marks[0].start), 5);
        assert_eq!(line_of(text, marks[0].id.unwrap()), 6);
        assert_eq!(line_of(text, marks[0].geometry.unwrap()), 7);
        // The nested "id" inside metadata must not be taken for the edge id.
        assert_eq!(line_of(text, marks[1].id.unwrap()), 12);
        assert_eq!(line_of(text, marks[1].startid.unwrap()), 13);
        assert_eq!(line_of(text, marks[1].endid.unwrap()), 14);
        assert_eq!(
            line_of(text, marks[1].metadata_key_or_id("environment")),
            11
        );
        assert_eq!(marks[1].metadata.len(), 2);
    }

    #[test]
    fn ignores_arrays_that_are_not_features() {
        let text = r#"{"other": [{"properties": {"id": 5}}], "features": []}"#;
        assert!(locate_features(text).is_empty());
    }
}
