//! Where a key of a cell file stands and how a user reads it: the checks
//! name keys as paths (`robot[0].joint_min[2]`); this turns such a path
//! into its byte span in the text (so that the error shows `LINE:COL` and
//! the line) and its name for people (`robot 1 (puma).joint_min value 3`,
//! robots counted from 1 as in LM), lists every missing key of a file in
//! one pass, and says serde's messages in words (no Rust type names).

use std::ops::Range;

use toml_edit::{ImDocument, Item, Table, TableLike, Value};

/// The cell text parsed with the spans of its keys and values.
pub(crate) type Doc<'a> = ImDocument<&'a str>;

/// One step of a key path: a key or an index (from 0).
#[derive(Debug, PartialEq)]
enum Step<'k> {
    Key(&'k str),
    Index(usize),
}

/// The steps of a path such as `robot[0].script[1][0]`.
fn steps(raw: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in raw.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            out.push(Step::Key(name));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let Some(end) = r.find(']') else { break };
            if let Ok(i) = r[..end].parse() {
                out.push(Step::Index(i));
            }
            rest = &r[end + 1..];
        }
    }
    out
}

/// A node of the document on the way down a path.
#[derive(Clone, Copy)]
enum Node<'d> {
    Table(&'d Table),
    Item(&'d Item),
    Value(&'d Value),
}

impl<'d> Node<'d> {
    fn table_like(self) -> Option<&'d dyn TableLike> {
        match self {
            Node::Table(t) => Some(t),
            Node::Item(i) => i.as_table_like(),
            Node::Value(v) => v.as_inline_table().map(|t| t as &dyn TableLike),
        }
    }

    fn key(self, k: &str) -> Option<(Option<Range<usize>>, Node<'d>)> {
        let (key, item) = self.table_like()?.get_key_value(k)?;
        Some((key.span(), Node::Item(item)))
    }

    /// The element `i` of an array of tables or of a value array, and
    /// whether it is a table of an array of tables (`[[robot]]`).
    fn index(self, i: usize) -> Option<(Option<Range<usize>>, Node<'d>, bool)> {
        match self {
            Node::Item(Item::ArrayOfTables(a)) => {
                let t = a.get(i)?;
                Some((t.span(), Node::Table(t), true))
            }
            Node::Item(Item::Value(Value::Array(a))) | Node::Value(Value::Array(a)) => {
                let v = a.get(i)?;
                let table = v.is_inline_table();
                Some((v.span(), Node::Value(v), table))
            }
            _ => None,
        }
    }

    /// The string `name` of a table, if it has one.
    fn name(self) -> Option<&'d str> {
        self.table_like()?.get("name")?.as_str()
    }
}

/// The span of the deepest part of `raw` the document has (a key's span
/// for a key, an element's for an index) and the path's name for people.
pub(crate) fn locate(doc: Option<&Doc>, raw: &str) -> (String, Option<Range<usize>>) {
    let mut node = doc.map(|d| Node::Table(d.as_table()));
    let mut span = None;
    let mut name = String::new();
    let mut value_indices = 0;
    for step in steps(raw) {
        match step {
            Step::Key(k) => {
                if !name.is_empty() {
                    name.push('.');
                }
                name.push_str(k);
                value_indices = 0;
                node = node.and_then(|n| n.key(k)).map(|(s, next)| {
                    span = s.or(span.take());
                    next
                });
            }
            Step::Index(i) => {
                let found = node.and_then(|n| n.index(i));
                match &found {
                    // a table of an array (`[[robot]]`): counted from 1, named
                    Some((_, n, true)) if value_indices == 0 => {
                        name.push_str(&format!(" {}", i + 1));
                        if let Some(label) = n.name() {
                            name.push_str(&format!(" ({label})"));
                        }
                    }
                    Some(_) => {
                        let word = if value_indices == 0 { "value" } else { "item" };
                        name.push_str(&format!(" {word} {}", i + 1));
                        value_indices += 1;
                    }
                    // not in the text (a default): a table of the top-level
                    // array is a robot, object…; deeper, a value
                    None if !name.contains('.') => name.push_str(&format!(" {}", i + 1)),
                    None => name.push_str(&format!(" value {}", i + 1)),
                }
                node = found.map(|(s, next, _)| {
                    span = s.or(span.take());
                    next
                });
            }
        }
    }
    (name, span)
}

/// The keys a section cannot do without, by section (`robot` is every
/// `[[robot]]`, `robot.cartesian` the `cartesian` table of each), with
/// what each holds. Serde reports only the first missing key; this list
/// lets one report name them all (the serde structs of cell/ are the
/// schema; a test checks this list against them).
pub(crate) const REQUIRED: &[(&str, &[(&str, &str)])] = &[
    (
        "robot",
        &[
            ("name", "the robot's name, e.g. name = \"puma\""),
            ("urdf", "the path of the robot's URDF file"),
            (
                "joint_acceleration",
                "one acceleration per joint [rad/s² or mm/s²] (a URDF has none)",
            ),
            (
                "cartesian",
                "{ speed = mm/s, acceleration = mm/s², rot_speed = rad/s, rot_acceleration = rad/s² }",
            ),
        ],
    ),
    (
        "robot.cartesian",
        &[
            ("speed", "the tool's speed limit [mm/s]"),
            ("acceleration", "the tool's acceleration limit [mm/s²]"),
            ("rot_speed", "the tool's rotation speed limit [rad/s]"),
            (
                "rot_acceleration",
                "the tool's rotation acceleration limit [rad/s²]",
            ),
        ],
    ),
    (
        "robot.via",
        &[
            ("radius", "the VIA neighbourhood radius [mm]"),
            ("rot_radius", "the VIA rotation radius [rad]"),
        ],
    ),
    (
        "robot.gripper",
        &[
            ("max_opening", "the fingers' largest opening [mm]"),
            ("speed", "the fingers' speed [mm/s]"),
            ("fingers", "the path of one finger's mesh (OBJ or STL, mm)"),
        ],
    ),
    (
        "robot.force",
        &[
            ("stiffness", "the contact stiffness [N/mm]"),
            ("noise", "the sensor noise [N]"),
            ("max_penetration", "the deepest contact allowed [mm]"),
        ],
    ),
    (
        "object",
        &[
            ("name", "the object's name"),
            ("id", "the object's number (an integer)"),
            ("mesh", "the path of its mesh (OBJ or STL, mm)"),
        ],
    ),
    ("camera", &[("id", "the camera's number (an integer)")]),
    (
        "channel",
        &[
            ("number", "the channel's number (an integer)"),
            ("name", "the channel's LM name"),
            (
                "kind",
                "\"boolean\", \"integer\", \"real\", \"vector\" or \"transform\"",
            ),
        ],
    ),
    ("manual", &[("jog", "\"terminal\" or the path of a jog script")]),
];

/// One missing key: its path (`robot[0].cartesian.speed`) and what it holds.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Absent {
    pub raw: String,
    pub expected: &'static str,
}

/// Every key of [`REQUIRED`] the document lacks, in file order of their
/// sections. A section of the wrong type is left to serde's message.
pub(crate) fn absent_keys(doc: &Doc) -> Vec<Absent> {
    let root = Node::Table(doc.as_table());
    let mut out = Vec::new();
    for (section, keys) in REQUIRED {
        let (top, sub) = match section.split_once('.') {
            Some((t, s)) => (t, Some(s)),
            None => (*section, None),
        };
        // the tables of the section, with their paths
        let mut tables: Vec<(String, Node)> = Vec::new();
        if let Some((_, n)) = root.key(top) {
            match n {
                Node::Item(Item::ArrayOfTables(_)) | Node::Item(Item::Value(Value::Array(_))) => {
                    let mut i = 0;
                    while let Some((_, e, _)) = n.index(i) {
                        tables.push((format!("{top}[{i}]"), e));
                        i += 1;
                    }
                }
                _ => tables.push((top.to_string(), n)),
            }
        }
        for (path, t) in tables {
            let (path, t) = match sub {
                None => (path, t),
                Some(s) => match t.key(s) {
                    Some((_, n)) => (format!("{path}.{s}"), n),
                    None => continue,
                },
            };
            let Some(table) = t.table_like() else {
                continue;
            };
            for (k, expected) in keys.iter() {
                if !table.contains_key(k) {
                    out.push(Absent {
                        raw: format!("{path}.{k}"),
                        expected,
                    });
                }
            }
        }
    }
    out
}

/// A serde message in words: `invalid type: string "a", expected f64`
/// becomes `expected a number, found the string "a"`; an unknown key or
/// value gets a `did you mean` help when one name is close.
pub(crate) fn serde_in_words(message: &str) -> (String, Option<String>) {
    let message = message.trim();
    // a wrong type and a wrong value read alike: what was expected, what was found
    for prefix in ["invalid type: ", "invalid value: "] {
        let pair = message
            .strip_prefix(prefix)
            .and_then(|rest| rest.split_once(", expected "));
        if let Some((found, expected)) = pair {
            return (
                format!(
                    "expected {}, found {}",
                    type_words(expected),
                    found_words(found)
                ),
                None,
            );
        }
    }
    if let Some(rest) = message.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            return (
                format!("expected {}, found {n} values", type_words(expected)),
                None,
            );
        }
    }
    for (prefix, what) in [("unknown field ", "key"), ("unknown variant ", "value")] {
        if let Some(rest) = message.strip_prefix(prefix) {
            let (name, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
            let name = name.trim_matches('`');
            let known: Vec<&str> = expected
                .trim_start_matches("one of ")
                .split(", ")
                .map(|s| s.trim_matches('`'))
                .filter(|s| !s.is_empty())
                .collect();
            let shown = |s: &str| {
                if what == "value" {
                    format!("\"{s}\"")
                } else {
                    format!("`{s}`")
                }
            };
            let list: Vec<String> = known.iter().map(|s| shown(s)).collect();
            let text = match list.len() {
                0 => format!("unknown {what} {}; there is none here", shown(name)),
                1 => format!(
                    "unknown {what} {}; the only one is {}",
                    shown(name),
                    list[0]
                ),
                _ => format!(
                    "unknown {what} {}; expected one of {}",
                    shown(name),
                    list.join(", ")
                ),
            };
            let help = closest(name, &known).map(|c| format!("did you mean {}?", shown(c)));
            return (text, help);
        }
    }
    if let Some(rest) = message.strip_prefix("missing field ") {
        return (format!("missing key {rest}"), None);
    }
    if let Some(rest) = message.strip_prefix("duplicate key ") {
        return (format!("key {rest} is given twice"), None);
    }
    (message.to_string(), None)
}

/// The candidate nearest to `name`, if near enough to be a typo.
fn closest<'c>(name: &str, candidates: &[&'c str]) -> Option<&'c str> {
    candidates
        .iter()
        .map(|c| (strsim::levenshtein(&name.to_lowercase(), c), *c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// What serde expected, in words.
fn type_words(expected: &str) -> String {
    let e = expected.trim();
    match e {
        "f64" | "f32" => return "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => return "a whole number ≥ 0".into(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => return "a whole number".into(),
        "a sequence" => return "an array".into(),
        "a map" => return "a table".into(),
        "path string" | "a borrowed path" => return "a path (a string)".into(),
        "a string" | "a boolean" | "a table" => return e.into(),
        _ => {}
    }
    if let Some(n) = e.strip_prefix("an array of length ") {
        return format!("an array of {n} values");
    }
    if let Some(n) = e
        .strip_prefix("a tuple of size ")
        .or_else(|| e.strip_prefix("tuple of "))
    {
        let n = n.trim_end_matches(" elements");
        return format!("an array of {n} values");
    }
    if e.starts_with("struct ") {
        return "a table".into();
    }
    if e.starts_with("enum ") || e.starts_with("variant identifier") {
        return "one of its names (a string)".into();
    }
    e.to_string()
}

/// What serde found, in words.
fn found_words(found: &str) -> String {
    let f = found.trim();
    let strip = |s: &str| s.trim_matches('`').to_string();
    if let Some(v) = f.strip_prefix("string ") {
        return format!("the string {v}");
    }
    if let Some(v) = f.strip_prefix("integer ") {
        return format!("the integer {}", strip(v));
    }
    if let Some(v) = f.strip_prefix("floating point ") {
        return format!("the number {}", strip(v));
    }
    if let Some(v) = f.strip_prefix("boolean ") {
        return strip(v);
    }
    match f {
        "sequence" => "an array".into(),
        "map" => "a table".into(),
        _ => f.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_split_keys_and_indices() {
        assert_eq!(
            steps("robot[0].script[1][0]"),
            vec![
                Step::Key("robot"),
                Step::Index(0),
                Step::Key("script"),
                Step::Index(1),
                Step::Index(0)
            ]
        );
    }

    #[test]
    fn locate_names_robots_from_one_and_finds_the_key() {
        let text = "[[robot]]\nname = \"a\"\n[[robot]]\nname = \"puma\"\njoint_min = [0, 1, 2]\ncartesian = { speed = 0 }\n";
        let doc = Doc::parse(text).unwrap();
        let (name, span) = locate(Some(&doc), "robot[1].cartesian.speed");
        assert_eq!(name, "robot 2 (puma).cartesian.speed");
        assert_eq!(&text[span.unwrap()], "speed");
        let (name, span) = locate(Some(&doc), "robot[1].joint_min[2]");
        assert_eq!(name, "robot 2 (puma).joint_min value 3");
        assert_eq!(&text[span.unwrap()], "2");
        // a key the text lacks: the deepest part it has
        let (name, span) = locate(Some(&doc), "robot[0].home");
        assert_eq!(name, "robot 1 (a).home");
        assert!(text[span.unwrap()].starts_with("[[robot]]\nname = \"a\""));
    }

    #[test]
    fn absent_keys_lists_every_missing_key() {
        let text = "[[robot]]\nurdf = \"a\"\ncartesian = { speed = 1, acceleration = 2 }\n[[object]]\nname = \"x\"\n";
        let doc = Doc::parse(text).unwrap();
        let raws: Vec<String> = absent_keys(&doc).into_iter().map(|a| a.raw).collect();
        assert_eq!(
            raws,
            [
                "robot[0].name",
                "robot[0].joint_acceleration",
                "robot[0].cartesian.rot_speed",
                "robot[0].cartesian.rot_acceleration",
                "object[0].id",
                "object[0].mesh"
            ]
        );
    }

    /// The list of required keys follows the serde structs: the first
    /// listed key of each section is what serde reports missing first in
    /// an empty section (a new required field put first shows here).
    #[test]
    fn required_keys_match_the_serde_structs() {
        use crate::cell::*;
        fn first_missing<T: serde::de::DeserializeOwned>(text: &str) -> String {
            match toml::from_str::<T>(text) {
                Ok(_) => String::new(),
                Err(e) => e.message().to_string(),
            }
        }
        let cases: [(&str, String); 7] = [
            ("robot.cartesian", first_missing::<CartesianLimits>("")),
            ("robot.via", first_missing::<Via>("")),
            ("robot.gripper", first_missing::<robot::GripperSection>("")),
            ("robot.force", first_missing::<ForceSensor>("")),
            ("object", first_missing::<ObjectSection>("")),
            ("camera", first_missing::<CameraSection>("")),
            ("channel", first_missing::<ChannelSection>("")),
        ];
        for (section, message) in cases {
            let keys = REQUIRED.iter().find(|(s, _)| *s == section).unwrap().1;
            assert_eq!(
                message,
                format!("missing field `{}`", keys[0].0),
                "{section}"
            );
        }
        assert_eq!(
            first_missing::<ManualSection>(""),
            "missing field `jog`".to_string()
        );
        // RobotSection's required keys are options checked by its check.
        assert_eq!(first_missing::<RobotSection>(""), "");
    }

    #[test]
    fn serde_messages_in_words() {
        assert_eq!(
            serde_in_words("invalid type: string \"a\", expected f64").0,
            "expected a number, found the string \"a\""
        );
        assert_eq!(
            serde_in_words("invalid length 5, expected an array of length 6").0,
            "expected an array of 6 values, found 5 values"
        );
        let (m, help) = serde_in_words("unknown field `sped`, expected one of `speed`, `name`");
        assert_eq!(m, "unknown key `sped`; expected one of `speed`, `name`");
        assert_eq!(help.as_deref(), Some("did you mean `speed`?"));
        assert_eq!(
            serde_in_words("invalid type: integer `3`, expected struct RobotSection").0,
            "expected a table, found the integer 3"
        );
    }
}
