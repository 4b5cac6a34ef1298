//! The YAML of the IMU calibration files of OpenVINS, Kalibr and ROS `imu_calib`
//! (docs/method.md 9.9), read by a maintained YAML 1.2 parser (`yaml-rust2`) into a small tree
//! whose nodes carry their line, so that every error says where. OpenCV's `%YAML:1.0` first line
//! (not a YAML 1.2 directive) is blanked first; OpenCV matrices (`!!opencv-matrix` with `rows`,
//! `cols` and `data`) read as matrices; anchors and aliases are resolved; a duplicated key is
//! refused with its line.
//!
//! Entry points: `parse` and the accessors of `Node`.

use crate::error::{Error, Result};
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;

/// A parsed value with the 1-based line it starts on.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Scalar(String, usize),
    Seq(Vec<Node>, usize),
    Map(Vec<(String, Node)>, usize),
}

fn error(label: &str, line: usize, message: String) -> Error {
    Error::Parse {
        path: label.to_string(),
        line: Some(line),
        column: None,
        message,
    }
}

/// Builds the tree from the parser's events.
struct Builder<'a> {
    label: &'a str,
    /// Open collections: a sequence or a mapping (with its pending key), its line, its anchor.
    stack: Vec<(Open, usize, usize)>,
    anchors: std::collections::HashMap<usize, Node>,
    root: Option<Node>,
    error: Option<Error>,
    documents: usize,
}

enum Open {
    Seq(Vec<Node>),
    Map(Vec<(String, Node)>, Option<String>),
}

impl Builder<'_> {
    fn fail(&mut self, line: usize, message: String) {
        if self.error.is_none() {
            self.error = Some(error(self.label, line, message));
        }
    }

    /// Hand a finished node to its parent (or make it the document).
    fn add(&mut self, node: Node, anchor: usize) {
        if anchor > 0 {
            self.anchors.insert(anchor, node.clone());
        }
        match self.stack.last_mut() {
            None => {
                if self.root.is_some() {
                    let l = node_line(&node);
                    self.fail(l, "a second YAML document; give one document".into());
                }
                self.root = Some(node);
            }
            Some((Open::Seq(items), _, _)) => items.push(node),
            Some((Open::Map(entries, key), _, _)) => match key.take() {
                None => match node {
                    Node::Scalar(k, line) => {
                        if entries.iter().any(|(e, _)| *e == k) {
                            let message = format!("the key `{k}` is given twice");
                            self.fail(line, message);
                        } else {
                            *key = Some(k);
                        }
                    }
                    other => {
                        let l = node_line(&other);
                        self.fail(l, "a key that is not a plain value".into());
                    }
                },
                Some(k) => entries.push((k, node)),
            },
        }
    }
}

fn node_line(n: &Node) -> usize {
    match n {
        Node::Scalar(_, l) | Node::Seq(_, l) | Node::Map(_, l) => *l,
    }
}

impl MarkedEventReceiver for Builder<'_> {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        if self.error.is_some() {
            return;
        }
        let line = mark.line().max(1);
        match ev {
            Event::DocumentStart => {
                self.documents += 1;
            }
            Event::Scalar(value, _, anchor, _) => self.add(Node::Scalar(value, line), anchor),
            Event::SequenceStart(anchor, _) => {
                self.stack.push((Open::Seq(Vec::new()), line, anchor))
            }
            Event::MappingStart(anchor, _) => {
                self.stack.push((Open::Map(Vec::new(), None), line, anchor))
            }
            Event::SequenceEnd | Event::MappingEnd => {
                let Some((open, l, anchor)) = self.stack.pop() else {
                    return;
                };
                let node = match open {
                    Open::Seq(items) => Node::Seq(items, l),
                    Open::Map(entries, _) => Node::Map(entries, l),
                };
                self.add(node, anchor);
            }
            Event::Alias(id) => match self.anchors.get(&id).cloned() {
                Some(n) => self.add(n, 0),
                None => self.fail(line, "an alias to an anchor not defined before it".into()),
            },
            Event::StreamStart | Event::StreamEnd | Event::DocumentEnd | Event::Nothing => {}
        }
    }
}

/// Parse a YAML document into a tree of nodes with their lines.
pub(crate) fn parse(text: &str, label: &str) -> Result<Node> {
    // OpenCV writes `%YAML:1.0` (not a YAML 1.2 directive) on the first line: blanked, so
    // that the lines keep their numbers.
    let text: std::borrow::Cow<'_, str> = match text.trim_start_matches('\u{feff}').split_once('\n')
    {
        Some((first, rest)) if first.trim_start().starts_with("%YAML:") => {
            format!("\n{rest}").into()
        }
        None if text.trim_start().starts_with("%YAML:") => "".into(),
        _ => text.into(),
    };
    let mut b = Builder {
        label,
        stack: Vec::new(),
        anchors: std::collections::HashMap::new(),
        root: None,
        error: None,
        documents: 0,
    };
    let mut parser = Parser::new_from_str(&text);
    if let Err(e) = parser.load(&mut b, true) {
        return Err(error(
            label,
            e.marker().line().max(1),
            format!("not valid YAML: {}", e.info()),
        ));
    }
    if let Some(e) = b.error {
        return Err(e);
    }
    match b.root {
        Some(n @ Node::Map(..)) => Ok(n),
        Some(Node::Scalar(s, _)) if s.is_empty() => Err(Error::Empty {
            what: label.to_string(),
            hint: "the file holds no YAML mapping; give the calibration file".into(),
        }),
        None => Err(Error::Empty {
            what: label.to_string(),
            hint: "the file holds no YAML mapping; give the calibration file".into(),
        }),
        Some(other) => Err(error(
            label,
            node_line(&other),
            "the document is not a mapping of keys to values; give the calibration file".into(),
        )),
    }
}

impl Node {
    pub(crate) fn line(&self) -> usize {
        node_line(self)
    }

    /// The value of `key` in a mapping.
    pub(crate) fn get(&self, key: &str) -> Option<&Node> {
        match self {
            Node::Map(entries, _) => entries.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    pub(crate) fn as_str(&self) -> Option<&str> {
        match self {
            Node::Scalar(s, _) => Some(s),
            _ => None,
        }
    }

    /// A finite number.
    pub(crate) fn number(&self, what: &str, label: &str) -> Result<f64> {
        match self {
            Node::Scalar(s, l) => s
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| error(label, *l, format!("`{what}`: `{s}` is not a finite number"))),
            other => Err(error(
                label,
                other.line(),
                format!("`{what}` must be a number"),
            )),
        }
    }

    /// The data of an OpenCV matrix (`!!opencv-matrix`: `rows`, `cols`, `data`), when this is one.
    fn opencv(&self) -> Option<(usize, usize, &[Node])> {
        let rows = self.get("rows")?.as_str()?.trim().parse().ok()?;
        let cols = self.get("cols")?.as_str()?.trim().parse().ok()?;
        match self.get("data")? {
            Node::Seq(d, _) => Some((rows, cols, d)),
            _ => None,
        }
    }

    /// A flat list of `n` numbers (a list, or an OpenCV matrix of `n` values).
    pub(crate) fn numbers(&self, n: usize, what: &str, label: &str) -> Result<Vec<f64>> {
        match self {
            Node::Seq(items, _) if items.len() == n => {
                items.iter().map(|v| v.number(what, label)).collect()
            }
            m @ Node::Map(..)
                if m.opencv()
                    .is_some_and(|(r, c, d)| r * c == n && d.len() == n) =>
            {
                let (_, _, d) = m.opencv().expect("checked");
                d.iter().map(|v| v.number(what, label)).collect()
            }
            other => Err(error(
                label,
                other.line(),
                format!("`{what}` must be a list of {n} numbers"),
            )),
        }
    }

    /// A 3 × 3 matrix written as a list of three rows (or an OpenCV 3 × 3 matrix).
    pub(crate) fn matrix3(&self, what: &str, label: &str) -> Result<[[f64; 3]; 3]> {
        match self {
            Node::Seq(rows, _) if rows.len() == 3 => {
                let mut m = [[0.0; 3]; 3];
                for (i, r) in rows.iter().enumerate() {
                    let v = r.numbers(3, what, label)?;
                    m[i] = [v[0], v[1], v[2]];
                }
                Ok(m)
            }
            m @ Node::Map(..)
                if m.opencv()
                    .is_some_and(|(r, c, d)| r == 3 && c == 3 && d.len() == 9) =>
            {
                let v = m.numbers(9, what, label)?;
                Ok([[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]])
            }
            other => Err(error(
                label,
                other.line(),
                format!(
                    "`{what}` must be a 3 x 3 matrix written as a list of three rows of three numbers"
                ),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_kalibr_and_imu_calib_layouts() {
        let text = "%YAML:1.0 # need to specify the file type at the top!\n\nimu0:\n  T_i_b:\n    - [1.0, 0.0, 0.0, 0.0]\n    - [0.0, 1.0, 0.0, 0.0]\n  model: \"kalibr\" # comment\n  Ta:\n    - [ 1.0, 0.0, 0.0 ]\n    - [ 0.0, 1.0, 0.0 ]\n    - [ 0.0, 0.0, 1.0 ]\n  rostopic: /imu0\n";
        let n = parse(text, "t").unwrap();
        let imu = n.get("imu0").unwrap();
        assert_eq!(imu.get("model").unwrap().as_str(), Some("kalibr"));
        assert_eq!(imu.get("Ta").unwrap().line(), 9);
        assert_eq!(
            imu.get("Ta").unwrap().matrix3("Ta", "t").unwrap()[1][1],
            1.0
        );
        assert_eq!(imu.get("rostopic").unwrap().as_str(), Some("/imu0"));
        let block = "SM:\n- 1.0\n- 0\n- 0\n- 0\n- 1\n- 0\n- 0\n- 0\n- 1\nbias:\n  - 0.1\n  - -0.2\n  - 3e-1\n";
        let n = parse(block, "t").unwrap();
        assert_eq!(n.get("SM").unwrap().numbers(9, "SM", "t").unwrap()[4], 1.0);
        assert_eq!(
            n.get("bias").unwrap().numbers(3, "bias", "t").unwrap()[2],
            0.3
        );
        let flow = "Ta: [[1.0, 0.0,\n      0.0], [0, 1, 0], [0, 0, 1]]\n";
        assert_eq!(
            parse(flow, "t")
                .unwrap()
                .get("Ta")
                .unwrap()
                .matrix3("Ta", "t")
                .unwrap()[0][0],
            1.0
        );
    }

    #[test]
    fn what_the_old_subset_refused_reads_now() {
        // OpenCV matrices, anchors and aliases, flow mappings, block strings.
        let text = "%YAML:1.0\nTa: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [1, 0, 0, 0, 2, 0, 0, 0, 3]\nbase: &b [0.5, 0.25, 0.125]\nbias: *b\nmeta: {a: 1, b: 2}\nnote: |\n  two\n  lines\n";
        let n = parse(text, "c.yaml").unwrap();
        assert_eq!(n.get("Ta").unwrap().matrix3("Ta", "c").unwrap()[2][2], 3.0);
        assert_eq!(
            n.get("bias").unwrap().numbers(3, "bias", "c").unwrap()[2],
            0.125
        );
        assert_eq!(n.get("meta").unwrap().get("b").unwrap().as_str(), Some("2"));
        assert_eq!(n.get("note").unwrap().as_str(), Some("two\nlines\n"));
    }

    #[test]
    fn bad_yaml_is_refused_with_its_line() {
        let e = parse("a: 1\nTa: !!opencv-matrix\n  rows: 3\n", "f.yaml").unwrap();
        let e = e.get("Ta").unwrap().matrix3("Ta", "f.yaml").unwrap_err();
        assert!(matches!(e, Error::Parse { line: Some(3), .. }), "{e:?}");
        assert!(e.to_string().contains("list of three rows"), "{e}");
        let e = parse("a: [1, 2\n", "f.yaml").unwrap_err();
        assert!(e.to_string().contains("not valid YAML"), "{e}");
        let e = parse("a: 1\na: 2\n", "f.yaml").unwrap_err();
        assert!(matches!(e, Error::Parse { line: Some(2), .. }), "{e:?}");
        assert!(e.to_string().contains("twice"), "{e}");
        let e = parse("a: 1\n   b: 2\n", "f.yaml").unwrap_err();
        assert!(e.to_string().contains("not valid YAML"), "{e}");
        assert!(matches!(parse("", "f.yaml"), Err(Error::Empty { .. })));
        assert!(
            parse("- 1\n- 2\n", "f.yaml")
                .unwrap_err()
                .to_string()
                .contains("not a mapping")
        );
    }
}
