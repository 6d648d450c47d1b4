//! The syntax tree of LM (lm.md §3–8), as the parser builds it.
//!
//! Every node carries its [`Span`]. Names are canonical (upper case, accents
//! folded, `-` as `_`). Expressions carry an [`ExprId`] so later passes can
//! keep facts about them (types, resolutions) in side tables.
//! Nodes that failed to parse are kept as `Error` variants: the tree is
//! always whole, whatever the input.

use super::token::Lang;
use crate::diagnostic::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

/// A parsed source file: compilation units, or (for `lm check --syntax`) a
/// fragment of declarations and statements.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
    /// How many expression ids the parser gave out (ids are `0..expr_count`).
    pub expr_count: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Unit(Unit),
    Fragment(Fragment),
}

/// Declarations and statements outside any unit, as the thesis prints
/// program fragments.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    pub decls: Vec<DeclItem>,
    pub body: Vec<Stmt>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitKind {
    Programme,
    Procedure,
    Fonction,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub kind: UnitKind,
    pub name: Name,
    pub params: Vec<Param>,
    /// The result type of a FONCTION.
    pub result: Option<TypeSpec>,
    pub decls: Vec<DeclItem>,
    pub body: Vec<Stmt>,
    /// The table of the unit's first keyword (BOOLEEN printing, lm.md §5).
    pub lang: Lang,
    pub span: Span,
    /// The span of the `FIN` that ends the unit (or where it was expected).
    pub end: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Entier,
    Reel,
    Booleen,
    Vecteur,
    Trsf,
    Repere,
    Fichier,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Entier => "ENTIER",
            BaseType::Reel => "REEL",
            BaseType::Booleen => "BOOLEEN",
            BaseType::Vecteur => "VECTEUR",
            BaseType::Trsf => "TRSF",
            BaseType::Repere => "REPERE",
            BaseType::Fichier => "FICHIER",
        }
    }
}

/// A type as written: `REEL`, `TABLEAU(4,5) REEL`, or `TABLEAU REEL` in a
/// parameter list (an array of any size).
#[derive(Clone, Debug, PartialEq)]
pub struct TypeSpec {
    pub base: BaseType,
    pub array: Option<ArraySpec>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ArraySpec {
    /// Empty in parameter lists and EXT headers.
    pub dims: Vec<Expr>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ParamMode {
    #[default]
    Val,
    Adr,
    Etat,
}

impl ParamMode {
    pub fn name(self) -> &'static str {
        match self {
            ParamMode::Val => "VAL",
            ParamMode::Adr => "ADR",
            ParamMode::Etat => "ETAT",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub mode: ParamMode,
    /// Whether the mode was written (VAL is the default).
    pub mode_written: bool,
    pub ty: TypeSpec,
    pub name: Name,
}

/// A parameter type in an EXT header: `[VAL|ADR|ETAT] [TABLEAU] type`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamType {
    pub mode: ParamMode,
    pub ty: TypeSpec,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileDir {
    Entree,
    Sortie,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FileEntry {
    pub name: Name,
    pub path: Option<(String, Span)>,
}

/// What may stand before a unit's `DEBUT`.
#[derive(Clone, Debug, PartialEq)]
pub enum DeclItem {
    Decl(Decl),
    Unit(Unit),
    Include(Include),
    /// An LM-GEO declaration (lm-geo.md): `lmgeo` rewrites it to plain LM.
    Geo(GeoDecl),
}

/// LM-GEO declarations (lm-geo.md §2, §4).
#[derive(Clone, Debug, PartialEq)]
pub enum GeoDecl {
    /// `OBJET pince [LIE A ROBOT [n] [PAR t]] [CELLULE "cube"];`
    Object {
        name: Name,
        linked: Option<ObjectLink>,
        cell: Option<(String, Span)>,
        span: Span,
    },
    /// `SITUATION s; relations FINSITUATION;`
    Situation {
        name: Name,
        relations: Vec<Relation>,
        span: Span,
    },
    /// `ASSEMBLAGE bloc = boite + couvercle SELON pose;`
    Assembly {
        name: Name,
        parts: Vec<Name>,
        using: Name,
        span: Span,
    },
}

/// `LIE A ROBOT [n] [PAR t]` of an OBJET.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectLink {
    pub robot: RobotRef,
    pub by: Option<Expr>,
}

/// `entity DE object` (or `entity DE part DE assembly`): `path` holds the
/// entity then the objects, innermost first.
#[derive(Clone, Debug, PartialEq)]
pub struct EntityRef {
    pub path: Vec<Name>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RelationKind {
    /// `EST-CONTRE(d)`: planes facing each other at distance d.
    Contre,
    /// `EST-PARALLELE-A[(d)]`: planes (with d) or lines (without).
    ParalleleA,
    /// `EST-ALIGNE-AVEC`: the same line.
    AligneAvec,
    /// `EST-SUR`: the same point.
    Sur,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Relation {
    pub placed: EntityRef,
    pub kind: RelationKind,
    pub distance: Option<Expr>,
    pub reference: EntityRef,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Include {
    pub path: String,
    pub span: Span,
    /// Filled by the include resolver with the included file's items.
    pub items: Vec<DeclItem>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Decl {
    Var {
        ty: TypeSpec,
        names: Vec<Name>,
        span: Span,
    },
    File {
        dir: Option<FileDir>,
        entries: Vec<FileEntry>,
        span: Span,
    },
    /// `EXT PROCEDURE P(REEL; VAL ENTIER);` / `EXT FONCTION F(REEL): REEL;`
    ExtUnit {
        kind: UnitKind,
        name: Name,
        params: Vec<ParamType>,
        result: Option<TypeSpec>,
        span: Span,
    },
    /// `EXT REEL X, Y;`: globals of the PROGRAMME seen from another unit.
    ExtVar {
        ty: TypeSpec,
        names: Vec<Name>,
        span: Span,
    },
}

/// A statement. Statements are stored by value in their lists, so the
/// node is kept small: the rare label and the expressions of the rarer
/// statements are boxed (`Stmt` was 360 bytes, moved on every push).
#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub label: Option<Box<Name>>,
    pub kind: StmtKind,
    pub span: Span,
}

/// Where ECRIRE writes or LIRE reads.
#[derive(Clone, Debug, PartialEq)]
pub enum IoTarget {
    Terminal,
    File(Name),
    Channels(Vec<Expr>),
}

/// `[DU] ROBOT [n]`; `number` is None for the default robot 1.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotRef {
    pub number: Option<Expr>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Guarded {
    pub cond: Expr,
    pub stmt: Stmt,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    Assign {
        target: Expr,
        value: Expr,
    },
    Call {
        name: Name,
        args: Vec<Expr>,
    },
    If {
        cond: Expr,
        then_branch: Vec<Stmt>,
        else_branch: Option<Vec<Stmt>>,
    },
    While {
        cond: Expr,
        body: Vec<Stmt>,
    },
    For {
        var: Name,
        from: Box<Expr>,
        to: Box<Expr>,
        step: Option<Box<Expr>>,
        body: Vec<Stmt>,
    },
    Case {
        arms: Vec<Guarded>,
        otherwise: Option<Box<Stmt>>,
    },
    Block(Vec<Stmt>),
    Goto(Name),
    Return(Option<Expr>),
    Write {
        items: Vec<Expr>,
        target: IoTarget,
    },
    Read {
        targets: Vec<Expr>,
        source: IoTarget,
    },
    Rewind(Name),
    Lier {
        frame: Box<Expr>,
        to: Box<Expr>,
        by: Option<Box<Expr>>,
    },
    Delier {
        frame: Box<Expr>,
        from: Option<Box<Expr>>,
    },
    Pause(Vec<Guarded>),
    Cycle(Vec<Stmt>),
    Manuel(Option<RobotRef>),
    Move(Box<Move>),
    SetSpeed {
        immediate: bool,
        robot: Option<Box<RobotRef>>,
        value: Box<Expr>,
    },
    Gripper {
        immediate: bool,
        action: GripperAction,
        robot: Option<Box<RobotRef>>,
        opts: Vec<MoveOpt>,
    },
    Actuate {
        immediate: bool,
        tool: Option<Expr>,
        robot: Option<Box<RobotRef>>,
        params: Vec<Expr>,
        opts: Vec<MoveOpt>,
    },
    StopRobot(Option<Expr>),
    StopTool {
        tool: Option<Expr>,
        robot: Option<Box<RobotRef>>,
    },
    When {
        cond: Expr,
        body: Box<Stmt>,
    },
    Enable(Name),
    Disable(Name),
    /// The blocks of `CODEBUT … COFIN`; a block's name is its label.
    Cobegin(Vec<Stmt>),
    /// `ENVOYER e A b`, or `ENVOYER SIGNAL A b` when `value` is None.
    Send {
        value: Option<Expr>,
        to: Name,
    },
    /// `RECEVOIR v DE b`, or `RECEVOIR SIGNAL DE b` when `target` is None.
    Receive {
        target: Option<Expr>,
        from: Name,
    },
    /// LM-GEO `REALISER s;`: the placed object's frame := reference * T.
    Achieve(Name),
    Empty,
    /// A statement that did not parse (already reported).
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub enum GripperAction {
    Open,
    Close,
    /// `ECARTER PINCE A e` (absolute, mm) or `DE e` (relative).
    Spread {
        relative: bool,
        value: Box<Expr>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Move {
    pub immediate: bool,
    pub target: MoveTarget,
    pub path: MovePath,
    pub opts: Vec<MoveOpt>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MoveTarget {
    /// The frame moved: a name or `ROBOT(i)`, an array element…
    Frame(Expr),
    /// `AXE j (A|DE) e {, AXE j (A|DE) e} [DU ROBOT n]`.
    Axes {
        goals: Vec<AxisGoal>,
        robot: Option<RobotRef>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct AxisGoal {
    pub joint: Expr,
    pub relative: bool,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MoveMode {
    Libre,
    Cartesien,
    Evitant { margin: Option<Expr> },
}

#[derive(Clone, Debug, PartialEq)]
pub struct ModeSpec {
    pub mode: MoveMode,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ViaPoint {
    pub point: Expr,
    pub mode: Option<ModeSpec>,
    /// Only `AVEC VITESSE` / `AVEC DUREE` stand here.
    pub opts: Vec<MoveOpt>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TableSource {
    File(Name),
    Path(String, Span),
}

#[derive(Clone, Debug, PartialEq)]
pub enum MovePath {
    /// `A e`: r goes to coincide with e.
    To {
        goal: Expr,
        mode: Option<ModeSpec>,
    },
    /// `DE t`: r goes to r * t.
    By {
        delta: Expr,
        mode: Option<ModeSpec>,
    },
    Via {
        points: Vec<ViaPoint>,
        goal: Expr,
        mode: Option<ModeSpec>,
    },
    Circle {
        tangent: bool,
        arc: Option<Expr>,
        p1: Expr,
        p2: Expr,
    },
    Table(TableSource),
    /// LM-GEO `POUR REALISER s`: to the pose the situation gives.
    Achieve(Name),
    /// Joint motions carry their goals in the target.
    Axes,
    /// Did not parse.
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MoveOpt {
    pub kind: MoveOptKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MoveOptKind {
    Speed(Expr),
    Duration(Expr),
    Frequency(Expr),
    Until(Expr),
    NoWait,
    When { cond: Expr, body: Box<Stmt> },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct ExprId(pub u32);

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub id: ExprId,
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Mul,
    Div,
    Add,
    Sub,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    And,
    Or,
}

impl BinOp {
    pub fn text(self) -> &'static str {
        match self {
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Eq => "=",
            BinOp::Ne => "/=",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::And => "ET",
            BinOp::Or => "OU",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Int(i64),
    Real(f64),
    Bool(bool),
    Str(String),
    Name(Name),
    /// `f(args)`: a function call, an array element, a state function
    /// (`ROBOT(2)`, `FZ(1)`), or a built-in (`TRSF(…)`, `VECT(…)`). The
    /// checker tells which. The name is boxed so that every expression
    /// is the size of a bare name (56 bytes, not 80).
    Call {
        name: Box<Name>,
        args: Vec<Expr>,
    },
    Unary {
        op: UnOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// Did not parse (already reported).
    Error,
}
