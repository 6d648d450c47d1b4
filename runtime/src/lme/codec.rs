//! The byte layout of `.lmo`, `.lmx` and `.lml` files and their loader
//! checks: a 4-byte magic, a format version, the payload length and an
//! FNV-1a checksum of the payload, then the payload in little-endian.
//!
//! Every read is bounds-checked and every table index is validated, so a
//! truncated, corrupt or foreign file gives a [`LoadError`], never a panic;
//! a loaded executable can be run without re-checking its code.

use super::motion::{Grip, Mode, Motion, MotionDesc, Slot, Statement, Table, ViaPoint};
use super::object::*;
pub use super::validate::{local_area, validate_executable, validate_unit};
use super::DecodeError;

/// Version 2: motion descriptors are typed ([`MotionDesc`]), not text forms.
/// Version 3: a statement-level QUAND carries its label (ACTIVER / DESACTIVER).
/// Version 4: CODEBUT carries its blocks' labels, ENVOYER / RECEVOIR the
/// type of their message (none: SIGNAL).
pub const VERSION: u16 = 4;
pub const MAGIC_OBJECT: [u8; 4] = *b"LM-O";
pub const MAGIC_EXECUTABLE: [u8; 4] = *b"LM-X";
pub const MAGIC_LIBRARY: [u8; 4] = *b"LM-L";
const HEADER: usize = 16;
/// Refuse absurd counts before allocating for them.
const MAX_COUNT: usize = 1 << 24;
/// Most memory cells (variables and array elements) a unit's activation or
/// the global memory may take.
pub const MAX_CELLS: u64 = 1 << 22;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoadError {
    #[error("not an LM {expected} file (it starts with {found:?})")]
    BadMagic {
        expected: &'static str,
        found: String,
    },
    #[error("LM {kind} file of format version {found}; this lm reads version {expected}")]
    WrongVersion {
        kind: &'static str,
        found: u16,
        expected: u16,
    },
    #[error("truncated file: {what} needs {needed} bytes at offset {offset}, the file has {len}")]
    Truncated {
        what: &'static str,
        needed: usize,
        offset: usize,
        len: usize,
    },
    #[error("corrupt file: checksum {found:#010x} where the header says {expected:#010x}")]
    Checksum { found: u32, expected: u32 },
    #[error("corrupt file: {detail}")]
    Corrupt { detail: String },
    #[error("corrupt file: unit {unit}: {source}")]
    Code {
        unit: String,
        #[source]
        source: DecodeError,
    },
}

fn corrupt(detail: impl Into<String>) -> LoadError {
    LoadError::Corrupt {
        detail: detail.into(),
    }
}

/// FNV-1a, 32 bits: cheap and enough to catch a damaged file (not an
/// integrity guarantee against a forger; the loader validates anyway).
pub fn checksum(bytes: &[u8]) -> u32 {
    crate::hash::fnv1a_32(bytes)
}

struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn len(&mut self, v: usize) {
        self.u32(v as u32);
    }
    fn i64(&mut self, v: i64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.buf.extend_from_slice(s.as_bytes());
    }
    fn ty(&mut self, t: Type) {
        self.u8(t.code());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// offset of `bytes` in the file, for messages
    base: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], LoadError> {
        if self.bytes.len() - self.pos < n {
            return Err(LoadError::Truncated {
                what,
                needed: n,
                offset: self.base + self.pos,
                len: self.base + self.bytes.len(),
            });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &'static str) -> Result<u8, LoadError> {
        Ok(self.take(1, what)?[0])
    }
    fn u16(&mut self, what: &'static str) -> Result<u16, LoadError> {
        let b = self.take(2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self, what: &'static str) -> Result<u32, LoadError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn count(&mut self, what: &'static str) -> Result<usize, LoadError> {
        let n = self.u32(what)? as usize;
        if n > MAX_COUNT || n > self.bytes.len() - self.pos {
            // every element takes at least one byte
            return Err(corrupt(format!(
                "{what}: count {n} is larger than the file"
            )));
        }
        Ok(n)
    }
    fn i64(&mut self, what: &'static str) -> Result<i64, LoadError> {
        let b = self.take(8, what)?;
        Ok(i64::from_le_bytes(b.try_into().map_err(|_| corrupt(what))?))
    }
    fn f64(&mut self, what: &'static str) -> Result<f64, LoadError> {
        let b = self.take(8, what)?;
        Ok(f64::from_le_bytes(b.try_into().map_err(|_| corrupt(what))?))
    }
    fn str(&mut self, what: &'static str) -> Result<String, LoadError> {
        let n = self.count(what)?;
        let b = self.take(n, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| corrupt(format!("{what}: not UTF-8")))
    }
    fn ty(&mut self, what: &'static str) -> Result<Type, LoadError> {
        let c = self.u8(what)?;
        Type::from_code(c).ok_or_else(|| corrupt(format!("{what}: type code {c}")))
    }
    fn bool(&mut self, what: &'static str) -> Result<bool, LoadError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(corrupt(format!("{what}: boolean byte {b}"))),
        }
    }
    fn list<T>(
        &mut self,
        what: &'static str,
        mut f: impl FnMut(&mut Self) -> Result<T, LoadError>,
    ) -> Result<Vec<T>, LoadError> {
        let n = self.count(what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(f(self)?);
        }
        Ok(v)
    }
}

fn seal(magic: [u8; 4], payload: Vec<u8>) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(&magic);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&checksum(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

fn unseal<'a>(
    bytes: &'a [u8],
    magic: [u8; 4],
    kind: &'static str,
) -> Result<Reader<'a>, LoadError> {
    let mut head = Reader {
        bytes,
        pos: 0,
        base: 0,
    };
    let found = head.take(4, "the magic number")?;
    if found != magic {
        return Err(LoadError::BadMagic {
            expected: kind,
            found: String::from_utf8_lossy(found).into_owned(),
        });
    }
    let version = head.u16("the format version")?;
    if version != VERSION {
        return Err(LoadError::WrongVersion {
            kind,
            found: version,
            expected: VERSION,
        });
    }
    let _flags = head.u16("the flags")?;
    let len = head.u32("the payload length")? as usize;
    let sum = head.u32("the checksum")?;
    let payload = head.take(len, "the payload")?;
    if head.pos != bytes.len() {
        return Err(corrupt(format!(
            "{} bytes after the end of the payload",
            bytes.len() - head.pos
        )));
    }
    let found = checksum(payload);
    if found != sum {
        return Err(LoadError::Checksum {
            found,
            expected: sum,
        });
    }
    Ok(Reader {
        bytes: payload,
        pos: 0,
        base: HEADER,
    })
}

fn finish(r: &Reader) -> Result<(), LoadError> {
    if r.pos != r.bytes.len() {
        return Err(corrupt(format!(
            "{} unread bytes at the end of the payload",
            r.bytes.len() - r.pos
        )));
    }
    Ok(())
}

fn put_kind(w: &mut Writer, k: UnitKind) {
    match k {
        UnitKind::Program => w.u8(0),
        UnitKind::Procedure => w.u8(1),
        UnitKind::Function(t) => {
            w.u8(2);
            w.ty(t)
        }
    }
}

fn get_kind(r: &mut Reader) -> Result<UnitKind, LoadError> {
    match r.u8("a unit kind")? {
        0 => Ok(UnitKind::Program),
        1 => Ok(UnitKind::Procedure),
        2 => Ok(UnitKind::Function(r.ty("a function type")?)),
        k => Err(corrupt(format!("unit kind {k}"))),
    }
}

fn put_param(w: &mut Writer, p: &ParamSig) {
    w.u8(match p.mode {
        ParamMode::Val => 0,
        ParamMode::Adr => 1,
        ParamMode::Etat => 2,
    });
    w.u8(p.array as u8);
    w.ty(p.ty);
}

fn get_param(r: &mut Reader) -> Result<ParamSig, LoadError> {
    let mode = match r.u8("a parameter mode")? {
        0 => ParamMode::Val,
        1 => ParamMode::Adr,
        2 => ParamMode::Etat,
        m => return Err(corrupt(format!("parameter mode {m}"))),
    };
    Ok(ParamSig {
        mode,
        array: r.bool("a parameter")?,
        ty: r.ty("a parameter type")?,
    })
}

fn put_file(w: &mut Writer, f: &FileDecl) {
    w.str(&f.name);
    w.u8(match f.dir {
        FileDir::Any => 0,
        FileDir::Input => 1,
        FileDir::Output => 2,
    });
    w.str(&f.path);
}

fn get_file(r: &mut Reader) -> Result<FileDecl, LoadError> {
    let name = r.str("a file name")?;
    let dir = match r.u8("a file direction")? {
        0 => FileDir::Any,
        1 => FileDir::Input,
        2 => FileDir::Output,
        d => return Err(corrupt(format!("file direction {d}"))),
    };
    Ok(FileDecl {
        name,
        dir,
        path: r.str("a file path")?,
    })
}

fn put_dims(w: &mut Writer, dims: &[u32]) {
    w.len(dims.len());
    for &d in dims {
        w.u32(d);
    }
}

fn get_dims(r: &mut Reader) -> Result<Vec<u32>, LoadError> {
    let dims = r.list("array bounds", |r| r.u32("an array bound"))?;
    if dims.len() > 3 || dims.contains(&0) {
        return Err(corrupt(format!("array bounds {dims:?}")));
    }
    Ok(dims)
}

fn put_unit(w: &mut Writer, u: &Unit) {
    w.str(&u.name);
    put_kind(w, u.kind);
    w.len(u.params.len());
    u.params.iter().for_each(|p| put_param(w, p));
    w.u8(u.english as u8);
    w.len(u.code.len());
    u.code.iter().for_each(|&c| w.u16(c));
    w.len(u.wide.len());
    u.wide.iter().for_each(|&c| w.u32(c));
    w.len(u.consts.len());
    for c in &u.consts {
        match c {
            Const::Int(i) => {
                w.u8(0);
                w.i64(*i)
            }
            Const::Real(x) => {
                w.u8(1);
                w.f64(*x)
            }
            Const::Bool(b) => {
                w.u8(2);
                w.u8(*b as u8)
            }
            Const::Str(s) => {
                w.u8(3);
                w.str(s)
            }
        }
    }
    w.len(u.branches.len());
    u.branches.iter().for_each(|&b| w.u32(b));
    u.locals.iter().for_each(|&n| w.u32(n));
    w.len(u.arrays.len());
    for a in &u.arrays {
        w.ty(a.ty);
        put_dims(w, &a.dims);
    }
    w.len(u.files.len());
    u.files.iter().for_each(|f| put_file(w, f));
    w.len(u.globals.len());
    for g in &u.globals {
        w.str(&g.name);
        w.ty(g.ty);
        w.u8(g.array as u8);
        w.u8(g.ext as u8);
    }
    w.len(u.defs.len());
    put_defs(w, &u.defs);
    w.len(u.calls.len());
    for c in &u.calls {
        w.str(&c.name);
        put_kind(w, c.kind);
        w.len(c.params.len());
        c.params.iter().for_each(|p| put_param(w, p));
        w.u32(c.line);
    }
    w.len(u.motions.len());
    u.motions.iter().for_each(|m| put_motion(w, m));
    w.len(u.lines.len());
    for l in &u.lines {
        w.u32(l.code);
        w.u32(l.line);
        w.u32(l.col);
    }
    w.len(u.names.len());
    for n in &u.names {
        w.u8(n.area);
        w.u32(n.index);
        w.str(&n.name);
    }
    w.str(&u.source);
}

/// `None` as `u32::MAX`, so an absent slot costs no tag byte.
fn put_slot(w: &mut Writer, s: Option<Slot>) {
    w.u32(s.unwrap_or(u32::MAX));
}

/// The type of an ENVOYER's or RECEVOIR's message: 0xff is SIGNAL.
fn message_type(r: &mut Reader) -> Result<Option<Type>, LoadError> {
    match r.u8("a message type")? {
        0xff => Ok(None),
        c => match Type::from_code(c) {
            Some(
                t @ (Type::Int | Type::Real | Type::Bool | Type::Vec | Type::Trsf | Type::Frame),
            ) => Ok(Some(t)),
            _ => Err(corrupt(format!("message type {c}"))),
        },
    }
}

fn get_slot(r: &mut Reader) -> Result<Option<Slot>, LoadError> {
    let s = r.u32("an operand slot")?;
    Ok((s != u32::MAX).then_some(s))
}

fn put_mode(w: &mut Writer, m: Mode) {
    match m {
        Mode::Free => w.u8(0),
        Mode::Cartesian => w.u8(1),
        Mode::Avoiding { margin } => {
            w.u8(2);
            put_slot(w, margin);
        }
    }
}

fn get_mode(r: &mut Reader) -> Result<Mode, LoadError> {
    Ok(match r.u8("a motion mode")? {
        0 => Mode::Free,
        1 => Mode::Cartesian,
        2 => Mode::Avoiding {
            margin: get_slot(r)?,
        },
        t => return Err(corrupt(format!("motion mode {t}"))),
    })
}

fn put_motion(w: &mut Writer, m: &MotionDesc) {
    match &m.kind {
        Statement::Move(mv) => {
            w.u8(0);
            match mv {
                Motion::Frame { relative, mode } => {
                    w.u8(0);
                    w.u8(*relative as u8);
                    put_mode(w, *mode);
                }
                Motion::Axes { relative, robot } => {
                    w.u8(1);
                    w.len(relative.len());
                    relative.iter().for_each(|&r| w.u8(r as u8));
                    put_slot(w, *robot);
                }
                Motion::Via { points, mode } => {
                    w.u8(2);
                    w.len(points.len());
                    for p in points {
                        put_mode(w, p.mode);
                        put_slot(w, p.speed);
                        put_slot(w, p.duration);
                    }
                    put_mode(w, *mode);
                }
                Motion::Circle { tangent, arc } => {
                    w.u8(3);
                    w.u8(*tangent as u8);
                    put_slot(w, *arc);
                }
                Motion::Follow(Table::File(name)) => {
                    w.u8(4);
                    w.str(name);
                }
                Motion::Follow(Table::Path(path)) => {
                    w.u8(5);
                    w.str(path);
                }
            }
        }
        Statement::Speed { robot, value } => {
            w.u8(1);
            put_slot(w, *robot);
            w.u32(*value);
        }
        Statement::Gripper { action, robot } => {
            w.u8(2);
            match action {
                Grip::Open => w.u8(0),
                Grip::Close => w.u8(1),
                Grip::Spread { relative, width } => {
                    w.u8(2 + *relative as u8);
                    w.u32(*width);
                }
            }
            put_slot(w, *robot);
        }
        Statement::Actuate {
            tool,
            robot,
            params,
        } => {
            w.u8(3);
            put_slot(w, *tool);
            put_slot(w, *robot);
            w.u32(*params);
        }
        Statement::StopRobot { robot } => {
            w.u8(4);
            put_slot(w, *robot);
        }
        Statement::StopTool { tool, robot } => {
            w.u8(5);
            put_slot(w, *tool);
            put_slot(w, *robot);
        }
        Statement::Manual { robot } => {
            w.u8(6);
            put_slot(w, *robot);
        }
        Statement::When { label } => {
            w.u8(7);
            w.str(label);
        }
        Statement::Enable { name } => {
            w.u8(8);
            w.str(name);
        }
        Statement::Disable { name } => {
            w.u8(9);
            w.str(name);
        }
        Statement::Cobegin { labels } => {
            w.u8(10);
            w.u32(labels.len() as u32);
            for l in labels {
                w.str(l);
            }
        }
        Statement::Send { to, ty } => {
            w.u8(11);
            w.str(to);
            w.u8(ty.map_or(0xff, Type::code));
        }
        Statement::Receive { from, ty } => {
            w.u8(12);
            w.str(from);
            w.u8(ty.map_or(0xff, Type::code));
        }
    }
    w.u8(m.immediate as u8);
    w.u8(m.no_wait as u8);
    put_slot(w, m.speed);
    put_slot(w, m.duration);
    put_slot(w, m.frequency);
    put_slot(w, m.until);
    w.len(m.when.len());
    m.when.iter().for_each(|&b| w.u32(b));
    m.pops.iter().for_each(|&p| w.u32(p));
    w.len(m.blocks.len());
    m.blocks.iter().for_each(|&b| w.u32(b));
}

fn get_motion(r: &mut Reader) -> Result<MotionDesc, LoadError> {
    let kind = match r.u8("a statement tag")? {
        0 => Statement::Move(match r.u8("a motion tag")? {
            0 => Motion::Frame {
                relative: r.bool("a motion flag")?,
                mode: get_mode(r)?,
            },
            1 => Motion::Axes {
                relative: r.list("axis goals", |r| r.bool("an axis goal"))?,
                robot: get_slot(r)?,
            },
            2 => Motion::Via {
                points: r.list("via points", |r| {
                    Ok(ViaPoint {
                        mode: get_mode(r)?,
                        speed: get_slot(r)?,
                        duration: get_slot(r)?,
                    })
                })?,
                mode: get_mode(r)?,
            },
            3 => Motion::Circle {
                tangent: r.bool("a motion flag")?,
                arc: get_slot(r)?,
            },
            4 => Motion::Follow(Table::File(r.str("a table file")?)),
            5 => Motion::Follow(Table::Path(r.str("a table path")?)),
            t => return Err(corrupt(format!("motion tag {t}"))),
        }),
        1 => Statement::Speed {
            robot: get_slot(r)?,
            value: r.u32("an operand slot")?,
        },
        2 => {
            let action = match r.u8("a gripper action")? {
                0 => Grip::Open,
                1 => Grip::Close,
                t @ (2 | 3) => Grip::Spread {
                    relative: t == 3,
                    width: r.u32("an operand slot")?,
                },
                t => return Err(corrupt(format!("gripper action {t}"))),
            };
            Statement::Gripper {
                action,
                robot: get_slot(r)?,
            }
        }
        3 => Statement::Actuate {
            tool: get_slot(r)?,
            robot: get_slot(r)?,
            params: r.u32("a parameter count")?,
        },
        4 => Statement::StopRobot {
            robot: get_slot(r)?,
        },
        5 => Statement::StopTool {
            tool: get_slot(r)?,
            robot: get_slot(r)?,
        },
        6 => Statement::Manual {
            robot: get_slot(r)?,
        },
        7 => Statement::When {
            label: r.str("a QUAND label")?,
        },
        8 => Statement::Enable {
            name: r.str("a task name")?,
        },
        9 => Statement::Disable {
            name: r.str("a task name")?,
        },
        10 => {
            let n = r.u32("a block count")?;
            let mut labels = Vec::new();
            for _ in 0..n {
                labels.push(r.str("a block label")?);
            }
            Statement::Cobegin { labels }
        }
        11 => Statement::Send {
            to: r.str("a task name")?,
            ty: message_type(r)?,
        },
        12 => Statement::Receive {
            from: r.str("a task name")?,
            ty: message_type(r)?,
        },
        t => return Err(corrupt(format!("statement tag {t}"))),
    };
    let mut m = MotionDesc::new(kind);
    m.immediate = r.bool("a statement flag")?;
    m.no_wait = r.bool("a statement flag")?;
    m.speed = get_slot(r)?;
    m.duration = get_slot(r)?;
    m.frequency = get_slot(r)?;
    m.until = get_slot(r)?;
    m.when = r.list("QUAND blocks", |r| r.u32("a block index"))?;
    for p in m.pops.iter_mut() {
        *p = r.u32("a pop count")?;
    }
    m.blocks = r.list("blocks", |r| r.u32("a block"))?;
    Ok(m)
}

fn get_unit(r: &mut Reader) -> Result<Unit, LoadError> {
    let mut u = Unit::new(r.str("a unit name")?, get_kind(r)?);
    u.params = r.list("parameters", get_param)?;
    u.english = r.bool("the language flag")?;
    u.code = r.list("code", |r| r.u16("a code word"))?;
    u.wide = r.list("wide operands", |r| r.u32("a wide operand"))?;
    u.consts = r.list("constants", |r| match r.u8("a constant tag")? {
        0 => Ok(Const::Int(r.i64("an integer constant")?)),
        1 => Ok(Const::Real(r.f64("a real constant")?)),
        2 => Ok(Const::Bool(r.bool("a boolean constant")?)),
        3 => Ok(Const::Str(r.str("a string constant")?)),
        t => Err(corrupt(format!("constant tag {t}"))),
    })?;
    u.branches = r.list("branches", |r| r.u32("a branch"))?;
    for n in u.locals.iter_mut() {
        *n = r.u32("a local count")?;
    }
    u.arrays = r.list("arrays", |r| {
        Ok(ArrayDecl {
            ty: r.ty("an array type")?,
            dims: get_dims(r)?,
        })
    })?;
    u.files = r.list("files", get_file)?;
    u.globals = r.list("globals", |r| {
        Ok(GlobalRef {
            name: r.str("a global name")?,
            ty: r.ty("a global type")?,
            array: r.bool("a global")?,
            ext: r.bool("a global")?,
        })
    })?;
    u.defs = r.list("definitions", get_def)?;
    u.calls = r.list("calls", |r| {
        Ok(CallRef {
            name: r.str("a callee name")?,
            kind: get_kind(r)?,
            params: r.list("parameters", get_param)?,
            line: r.u32("a line")?,
        })
    })?;
    u.motions = r.list("motion descriptors", get_motion)?;
    u.lines = r.list("line table", |r| {
        Ok(LineEntry {
            code: r.u32("a line entry")?,
            line: r.u32("a line entry")?,
            col: r.u32("a line entry")?,
        })
    })?;
    u.names = r.list("names", |r| {
        Ok(LocalName {
            area: r.u8("a name area")?,
            index: r.u32("a name index")?,
            name: r.str("a name")?,
        })
    })?;
    u.source = r.str("a unit source")?;
    validate_unit(&u)?;
    Ok(u)
}

pub fn write_object(o: &ObjectFile) -> Vec<u8> {
    let mut w = Writer { buf: Vec::new() };
    put_object(&mut w, o);
    seal(MAGIC_OBJECT, w.buf)
}

fn put_object(w: &mut Writer, o: &ObjectFile) {
    w.str(&o.source);
    w.len(o.units.len());
    o.units.iter().for_each(|u| put_unit(w, u));
}

fn get_object(r: &mut Reader) -> Result<ObjectFile, LoadError> {
    Ok(ObjectFile {
        source: r.str("the source name")?,
        units: r.list("units", get_unit)?,
    })
}

pub fn read_object(bytes: &[u8]) -> Result<ObjectFile, LoadError> {
    let mut r = unseal(bytes, MAGIC_OBJECT, "object (.lmo)")?;
    let o = get_object(&mut r)?;
    finish(&r)?;
    Ok(o)
}

pub fn write_library(l: &Library) -> Vec<u8> {
    let mut w = Writer { buf: Vec::new() };
    w.len(l.objects.len());
    l.objects.iter().for_each(|o| put_object(&mut w, o));
    seal(MAGIC_LIBRARY, w.buf)
}

pub fn read_library(bytes: &[u8]) -> Result<Library, LoadError> {
    let mut r = unseal(bytes, MAGIC_LIBRARY, "library (.lml)")?;
    let objects = r.list("objects", get_object)?;
    finish(&r)?;
    Ok(Library { objects })
}

pub fn write_executable(x: &Executable) -> Vec<u8> {
    let mut w = Writer { buf: Vec::new() };
    w.len(x.sources.len());
    x.sources.iter().for_each(|s| w.str(s));
    w.len(x.units.len());
    for lu in &x.units {
        put_unit(&mut w, &lu.unit);
        w.u32(lu.source);
        w.len(lu.global_map.len());
        lu.global_map.iter().for_each(|&g| w.u32(g));
        w.len(lu.call_map.len());
        lu.call_map.iter().for_each(|&c| w.u32(c));
    }
    w.u32(x.main);
    w.len(x.globals.len());
    put_defs(&mut w, &x.globals);
    x.global_sizes.iter().for_each(|&n| w.u32(n));
    seal(MAGIC_EXECUTABLE, w.buf)
}

fn put_defs(w: &mut Writer, defs: &[GlobalDef]) {
    for d in defs {
        w.str(&d.name);
        w.ty(d.ty);
        put_dims(w, &d.dims);
        match &d.file {
            None => w.u8(0),
            Some(f) => {
                w.u8(1);
                put_file(w, f)
            }
        }
        w.u32(d.slot);
        w.u32(d.base);
    }
}

fn get_def(r: &mut Reader) -> Result<GlobalDef, LoadError> {
    let name = r.str("a variable name")?;
    let ty = r.ty("a variable type")?;
    let dims = get_dims(r)?;
    let file = match r.u8("a file flag")? {
        0 => None,
        1 => Some(get_file(r)?),
        f => return Err(corrupt(format!("file flag {f}"))),
    };
    Ok(GlobalDef {
        name,
        ty,
        dims,
        file,
        slot: r.u32("a slot")?,
        base: r.u32("a base")?,
    })
}

pub fn read_executable(bytes: &[u8]) -> Result<Executable, LoadError> {
    let mut r = unseal(bytes, MAGIC_EXECUTABLE, "executable (.lmx)")?;
    let sources = r.list("sources", |r| r.str("a source name"))?;
    let units = r.list("units", |r| {
        Ok(LinkedUnit {
            unit: get_unit(r)?,
            source: r.u32("a source index")?,
            global_map: r.list("a global map", |r| r.u32("a global"))?,
            call_map: r.list("a call map", |r| r.u32("a callee"))?,
        })
    })?;
    let main = r.u32("the main unit")?;
    let globals = r.list("globals", get_def)?;
    let mut global_sizes = [0u32; area::COUNT];
    for n in global_sizes.iter_mut() {
        *n = r.u32("a global size")?;
    }
    finish(&r)?;
    let x = Executable {
        sources,
        units,
        main,
        globals,
        global_sizes,
    };
    validate_executable(&x)?;
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_errors_are_named() {
        let o = ObjectFile {
            source: "a.lm".into(),
            units: vec![],
        };
        let bytes = write_object(&o);
        assert_eq!(read_object(&bytes).unwrap(), o);
        assert!(matches!(
            read_object(&bytes[..10]),
            Err(LoadError::Truncated { .. })
        ));
        assert!(matches!(
            read_library(&bytes),
            Err(LoadError::BadMagic { .. })
        ));
        let mut v = bytes.clone();
        v[4] = 9;
        assert!(matches!(
            read_object(&v),
            Err(LoadError::WrongVersion { found: 9, .. })
        ));
        let mut c = bytes.clone();
        let last = c.len() - 1;
        c[last] ^= 0x40;
        assert!(matches!(read_object(&c), Err(LoadError::Checksum { .. })));
    }
}
