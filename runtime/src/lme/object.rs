//! The contents of LM-E files: compiled units with their tables, object
//! files (one source file), libraries (object files kept together) and
//! executables (linked units with every reference resolved and the global
//! memory laid out).

pub use super::motion::MotionDesc;

/// Static types of LM values as the object files record them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    Int,
    Real,
    Bool,
    Vec,
    Trsf,
    Frame,
    File,
}

impl Type {
    pub const ALL: [Type; 7] = [
        Type::Int,
        Type::Real,
        Type::Bool,
        Type::Vec,
        Type::Trsf,
        Type::Frame,
        Type::File,
    ];

    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn from_code(c: u8) -> Option<Type> {
        Type::ALL.get(c as usize).copied()
    }

    /// The French keyword, as the linker's messages show types.
    pub fn keyword(self) -> &'static str {
        match self {
            Type::Int => "ENTIER",
            Type::Real => "REEL",
            Type::Bool => "BOOLEEN",
            Type::Vec => "VECTEUR",
            Type::Trsf => "TRSF",
            Type::Frame => "REPERE",
            Type::File => "FICHIER",
        }
    }
}

/// Storage areas, each with its own base register per activation
/// (thesis ch. 2 §2.2 remark 2).
pub mod area {
    pub const INT: usize = 0;
    pub const REAL: usize = 1;
    pub const BOOL: usize = 2;
    pub const VEC: usize = 3;
    pub const TRSF: usize = 4;
    pub const FRAME: usize = 5;
    pub const FILE: usize = 6;
    /// array descriptors
    pub const ARRAY: usize = 7;
    /// `ADR` parameters: the address of the caller's variable
    pub const REF: usize = 8;
    /// `ETAT` parameters: a state variable or a variable re-read at each use
    pub const STATE: usize = 9;
    pub const COUNT: usize = 10;
    pub const NAMES: [&str; COUNT] = [
        "int", "real", "bool", "vec", "trsf", "frame", "file", "array", "ref", "state",
    ];

    /// The area that holds values of a type.
    pub fn of(t: super::Type) -> usize {
        t as usize
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParamMode {
    Val,
    Adr,
    Etat,
}

impl ParamMode {
    pub fn keyword(self) -> &'static str {
        match self {
            ParamMode::Val => "VAL",
            ParamMode::Adr => "ADR",
            ParamMode::Etat => "ETAT",
        }
    }
}

/// One formal parameter as a call site or a definition sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParamSig {
    pub mode: ParamMode,
    pub array: bool,
    pub ty: Type,
}

impl std::fmt::Display for ParamSig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.mode.keyword())?;
        if self.array {
            write!(f, " TABLEAU")?;
        }
        write!(f, " {}", self.ty.keyword())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnitKind {
    Program,
    Procedure,
    Function(Type),
}

/// A signature as written: `PROCEDURE P(VAL ENTIER; ADR REEL)`.
pub fn signature_text(name: &str, kind: UnitKind, params: &[ParamSig]) -> String {
    let mut s = match kind {
        UnitKind::Program => format!("PROGRAMME {name}"),
        UnitKind::Procedure => format!("PROCEDURE {name}"),
        UnitKind::Function(_) => format!("FONCTION {name}"),
    };
    if !params.is_empty() {
        let ps: Vec<String> = params.iter().map(|p| p.to_string()).collect();
        s.push_str(&format!("({})", ps.join("; ")));
    }
    if let UnitKind::Function(t) = kind {
        s.push_str(&format!(": {}", t.keyword()));
    }
    s
}

#[derive(Clone, Debug, PartialEq)]
pub enum Const {
    Int(i64),
    Real(f64),
    Bool(bool),
    Str(String),
}

/// A local array: element type and bounds (each index is 1..=bound).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ArrayDecl {
    pub ty: Type,
    pub dims: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileDir {
    Any,
    Input,
    Output,
}

/// A FICHIER variable: its name and where it lives.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileDecl {
    pub name: String,
    pub dir: FileDir,
    /// the `= "path"` of the declaration; else the lower-cased name
    pub path: String,
}

/// A use, by name, of a variable of the PROGRAMME.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlobalRef {
    pub name: String,
    pub ty: Type,
    pub array: bool,
    /// declared by `EXT type name;` (checked by the linker) rather than seen
    /// by scope inside the PROGRAMME's own file
    pub ext: bool,
}

/// A variable of the PROGRAMME, with its place in global memory (filled in
/// by the linker; `slot` is the index in its area, for an array the index
/// of its descriptor).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GlobalDef {
    pub name: String,
    pub ty: Type,
    pub dims: Vec<u32>,
    pub file: Option<FileDecl>,
    pub slot: u32,
    /// for an array: index of its first element in the element type's area
    pub base: u32,
}

/// A call, by name, of a procedure or function, with the signature the
/// caller assumed (its `EXT` header or the definition it saw).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CallRef {
    pub name: String,
    pub kind: UnitKind,
    pub params: Vec<ParamSig>,
    /// line of the `EXT` header or first call, for the linker's messages
    pub line: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineEntry {
    /// index of the first code word of the statement
    pub code: u32,
    pub line: u32,
    pub col: u32,
}

/// The source position (line, column) of code word `word` in a line table
/// sorted by code word: the last entry at or before it; `None` before the
/// first entry.
pub fn line_at(lines: &[LineEntry], word: u32) -> Option<(u32, u32)> {
    let i = lines.partition_point(|e| e.code <= word);
    i.checked_sub(1).map(|i| (lines[i].line, lines[i].col))
}

/// A local variable's name, for `lm dis`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LocalName {
    pub area: u8,
    pub index: u32,
    pub name: String,
}

/// One compiled PROGRAMME, PROCEDURE or FONCTION.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub name: String,
    pub kind: UnitKind,
    pub params: Vec<ParamSig>,
    /// the unit's first keyword is English (BOOLEEN prints TRUE/FALSE)
    pub english: bool,
    pub code: Vec<u16>,
    pub wide: Vec<u32>,
    pub consts: Vec<Const>,
    pub branches: Vec<u32>,
    /// slots per area for scalars, frames, files, array descriptors,
    /// references and state parameters (array elements come on top)
    pub locals: [u32; area::COUNT],
    /// the unit's own arrays, after its array parameters
    pub arrays: Vec<ArrayDecl>,
    /// the unit's own FICHIER variables
    pub files: Vec<FileDecl>,
    pub globals: Vec<GlobalRef>,
    /// for the PROGRAMME: its variables, the program's globals
    pub defs: Vec<GlobalDef>,
    pub calls: Vec<CallRef>,
    pub motions: Vec<MotionDesc>,
    pub lines: Vec<LineEntry>,
    pub names: Vec<LocalName>,
    /// the source file of a unit brought in by INCLURE; empty: the object
    /// file's source
    pub source: String,
}

impl Unit {
    pub fn new(name: impl Into<String>, kind: UnitKind) -> Unit {
        Unit {
            name: name.into(),
            kind,
            params: Vec::new(),
            english: false,
            code: Vec::new(),
            wide: Vec::new(),
            consts: Vec::new(),
            branches: Vec::new(),
            locals: [0; area::COUNT],
            arrays: Vec::new(),
            files: Vec::new(),
            globals: Vec::new(),
            defs: Vec::new(),
            calls: Vec::new(),
            motions: Vec::new(),
            lines: Vec::new(),
            names: Vec::new(),
            source: String::new(),
        }
    }

    /// The source position of code word `index`: the last line entry at or
    /// before it.
    pub fn line_of(&self, index: u32) -> Option<(u32, u32)> {
        line_at(&self.lines, index)
    }

    pub fn signature(&self) -> String {
        signature_text(&self.name, self.kind, &self.params)
    }
}

/// `.lmo`: the units of one source file.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectFile {
    /// the source file's name as given to the compiler
    pub source: String,
    pub units: Vec<Unit>,
}

/// `.lml`: object files kept together; the linker takes only the units a
/// program needs.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Library {
    pub objects: Vec<ObjectFile>,
}

/// A unit of an executable: its code and tables, and where its references
/// went.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkedUnit {
    pub unit: Unit,
    /// index into [`Executable::sources`]
    pub source: u32,
    /// per global reference: index into [`Executable::globals`]
    pub global_map: Vec<u32>,
    /// per call reference: index into [`Executable::units`]
    pub call_map: Vec<u32>,
}

/// `.lmx`: every unit resolved, the global memory laid out.
#[derive(Clone, Debug, PartialEq)]
pub struct Executable {
    pub sources: Vec<String>,
    pub units: Vec<LinkedUnit>,
    /// the PROGRAMME's unit
    pub main: u32,
    /// the PROGRAMME's variables with their slots
    pub globals: Vec<GlobalDef>,
    /// global slots per area (array elements included)
    pub global_sizes: [u32; area::COUNT],
}
