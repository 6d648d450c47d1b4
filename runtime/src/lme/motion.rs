//! The typed descriptor of a physical or parallel statement (lm.md §8–9):
//! what the statement is, its flags, and where each of its operands lies
//! among the values the VM pops for it, so that no consumer reads words
//! back out of a text form.
//!
//! The VM pops a statement's operands from four stacks (scalars, vectors,
//! transforms, addresses) in source order. Scalars are named here by their
//! *slot*, an index among the statement's scalar operands; transforms and
//! addresses come in the order each kind documents (a move's goal is
//! transform 0, the moved frame address 0).

use super::object::Type;
use std::fmt;

/// An index among a statement's scalar operands (ENTIER operands are
/// converted to REEL by codegen).
pub type Slot = u32;

/// One physical or parallel statement as codegen describes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MotionDesc {
    pub kind: Statement,
    /// `IMMEDIAT`: the statement acts on what is under way instead of
    /// waiting for it
    pub immediate: bool,
    /// `SANS ATTENTE`: the program goes on while the motion or action runs
    pub no_wait: bool,
    /// `AVEC VITESSE = c`
    pub speed: Option<Slot>,
    /// `AVEC DUREE = t` [s]
    pub duration: Option<Slot>,
    /// `AVEC FREQUENCE = f` [Hz] of the JUSQUA condition
    pub frequency: Option<Slot>,
    /// `JUSQUA c`: the condition's index in [`blocks`](Self::blocks)
    pub until: Option<u32>,
    /// `QUAND c FAIRE s` options: their indices in [`blocks`](Self::blocks),
    /// in source order
    pub when: Vec<u32>,
    /// values popped: scalar, vector, transform, address stacks
    pub pops: [u32; 4],
    /// branch numbers of the condition blocks (JUSQUA, QUAND) in source
    /// order, or of the CODEBUT blocks
    pub blocks: Vec<u32>,
}

impl MotionDesc {
    /// A descriptor of `kind` with no flags, options or operands.
    pub fn new(kind: Statement) -> MotionDesc {
        MotionDesc {
            kind,
            immediate: false,
            no_wait: false,
            speed: None,
            duration: None,
            frequency: None,
            until: None,
            when: Vec::new(),
            pops: [0; 4],
            blocks: Vec::new(),
        }
    }

    /// Every scalar slot the descriptor names (for the loader's checks).
    pub fn slots(&self) -> Vec<Slot> {
        let mut s: Vec<Slot> = [self.speed, self.duration, self.frequency]
            .into_iter()
            .flatten()
            .collect();
        s.extend(self.kind.slots());
        s
    }

    /// Every block index the descriptor names (for the loader's checks).
    pub fn block_indices(&self) -> impl Iterator<Item = u32> + '_ {
        self.until.iter().chain(self.when.iter()).copied()
    }
}

/// Which statement, with the operands of its own grammar.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Statement {
    /// `DEPLACER …`
    Move(Motion),
    /// `FIXER [IMMEDIAT] VITESSE [DU ROBOT n] A c`
    Speed { robot: Option<Slot>, value: Slot },
    /// `OUVRIR | FERMER | ECARTER [IMMEDIAT] PINCE [DU ROBOT n]`
    Gripper { action: Grip, robot: Option<Slot> },
    /// `ACTIONNER [IMMEDIAT] OUTIL [t] [DU ROBOT n] [(params)]`: the
    /// parameters are the operands after the tool and the robot, `params`
    /// of them, on their own stacks
    Actuate {
        tool: Option<Slot>,
        robot: Option<Slot>,
        params: u32,
    },
    /// `ARRETER [ROBOT n]`
    StopRobot { robot: Option<Slot> },
    /// `ARRETER OUTIL [t] [DU ROBOT n]`
    StopTool {
        tool: Option<Slot>,
        robot: Option<Slot>,
    },
    /// `MANUEL [ROBOT n]`
    Manual { robot: Option<Slot> },
    /// `[lbl:] QUAND c => s` as a statement: its block is `blocks[0]`;
    /// `label` names it for ACTIVER / DESACTIVER (empty: no label)
    When { label: String },
    /// `ACTIVER name`
    Enable { name: String },
    /// `DESACTIVER name`
    Disable { name: String },
    /// `CODEBUT … COFIN`: one code block per parallel branch (its branch
    /// number in [`MotionDesc::blocks`]), `labels[k]` the label of block k
    /// (empty: none), the names ENVOYER and RECEVOIR use
    Cobegin { labels: Vec<String> },
    /// `ENVOYER e A name`: the value `e` of type `ty` is on its stack (an
    /// ENTIER stays an ENTIER); `ty` `None`: `ENVOYER SIGNAL A name`
    Send { to: String, ty: Option<Type> },
    /// `RECEVOIR v DE name`: the address of v (of type `ty`) is address 0;
    /// `ty` `None`: `RECEVOIR SIGNAL DE name`
    Receive { from: String, ty: Option<Type> },
}

impl Statement {
    /// The statement's keyword, for messages.
    pub fn keyword(&self) -> &'static str {
        match self {
            Statement::Move(_) => "DEPLACER",
            Statement::Speed { .. } => "FIXER",
            Statement::Gripper { action, .. } => match action {
                Grip::Open => "OUVRIR",
                Grip::Close => "FERMER",
                Grip::Spread { .. } => "ECARTER",
            },
            Statement::Actuate { .. } => "ACTIONNER",
            Statement::StopRobot { .. } | Statement::StopTool { .. } => "ARRETER",
            Statement::Manual { .. } => "MANUEL",
            Statement::When { .. } => "QUAND",
            Statement::Enable { .. } => "ACTIVER",
            Statement::Disable { .. } => "DESACTIVER",
            Statement::Cobegin { .. } => "CODEBUT",
            Statement::Send { .. } => "ENVOYER",
            Statement::Receive { .. } => "RECEVOIR",
        }
    }

    fn slots(&self) -> Vec<Slot> {
        let mut s = Vec::new();
        match self {
            Statement::Move(m) => match m {
                Motion::Frame { mode, .. } => s.extend(mode.margin()),
                Motion::Axes { relative, robot } => {
                    s.extend(0..2 * relative.len() as u32);
                    s.extend(*robot);
                }
                Motion::Via { points, mode } => {
                    for p in points {
                        s.extend(p.mode.margin());
                        s.extend(p.speed);
                        s.extend(p.duration);
                    }
                    s.extend(mode.margin());
                }
                Motion::Circle { arc, .. } => s.extend(*arc),
                Motion::Follow(_) => {}
            },
            Statement::Speed { robot, value } => {
                s.extend(*robot);
                s.push(*value);
            }
            Statement::Gripper { action, robot } => {
                s.extend(*robot);
                if let Grip::Spread { width, .. } = action {
                    s.push(*width);
                }
            }
            Statement::Actuate { tool, robot, .. } | Statement::StopTool { tool, robot } => {
                s.extend(*tool);
                s.extend(*robot);
            }
            Statement::StopRobot { robot } | Statement::Manual { robot } => s.extend(*robot),
            Statement::When { .. }
            | Statement::Enable { .. }
            | Statement::Disable { .. }
            | Statement::Cobegin { .. }
            | Statement::Send { .. }
            | Statement::Receive { .. } => {}
        }
        s
    }
}

/// The path of a `DEPLACER`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Motion {
    /// `DEPLACER r (A | DE) e [EN mode]`: r is address 0, e transform 0
    Frame { relative: bool, mode: Mode },
    /// `DEPLACER AXE j (A | DE) v {, …} [DU ROBOT n]`: goal k's joint
    /// number is slot 2k and its value slot 2k + 1
    Axes {
        /// per goal: `DE` (relative) or `A`
        relative: Vec<bool>,
        robot: Option<Slot>,
    },
    /// `DEPLACER r VIA e1 [EN mode] [AVEC …], … A e [EN mode]`: r is
    /// address 0, the via points transforms 0.., the goal the last one
    Via { points: Vec<ViaPoint>, mode: Mode },
    /// `DEPLACER r SUIVANT CERCLE [TANGENT] [(arc)] PAR [p1, p2]`: r is
    /// address 0, p1 and p2 transforms 0 and 1
    Circle { tangent: bool, arc: Option<Slot> },
    /// `DEPLACER r SUIVANT (f | "path")`: r is address 0
    Follow(Table),
}

/// How a segment is travelled (`EN LIBRE`, the default, `EN CARTESIEN`,
/// `EN EVITANT [MARGE m]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Free,
    Cartesian,
    /// the margin's slot [mm], when MARGE is given
    Avoiding {
        margin: Option<Slot>,
    },
}

impl Mode {
    fn margin(&self) -> Option<Slot> {
        match self {
            Mode::Avoiding { margin } => *margin,
            _ => None,
        }
    }

    fn word(&self) -> &'static str {
        match self {
            Mode::Free => "LIBRE",
            Mode::Cartesian => "CARTESIEN",
            Mode::Avoiding { .. } => "EVITANT",
        }
    }
}

/// One via point of a VIA motion with its own options.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ViaPoint {
    pub mode: Mode,
    pub speed: Option<Slot>,
    pub duration: Option<Slot>,
}

/// The table a `SUIVANT` replays.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Table {
    /// a FICHIER variable (its name as written)
    File(String),
    /// a path literal
    Path(String),
}

/// What a gripper statement does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grip {
    Open,
    Close,
    /// `ECARTER PINCE (A | DE) w` [mm]
    Spread {
        relative: bool,
        width: Slot,
    },
}

/// The statement as a person names it: its keywords in the order of the
/// grammar, operands left out (`DEPLACER IMMEDIAT A CARTESIEN JUSQUA`).
impl fmt::Display for MotionDesc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.kind.keyword())?;
        let immediate = if self.immediate { " IMMEDIAT" } else { "" };
        match &self.kind {
            Statement::Move(m) => {
                f.write_str(immediate)?;
                match m {
                    Motion::Frame { relative, mode } => {
                        write!(f, " {} {}", if *relative { "DE" } else { "A" }, mode.word())?
                    }
                    Motion::Axes { relative, .. } => {
                        f.write_str(" AXE")?;
                        for &r in relative {
                            f.write_str(if r { " DE" } else { " A" })?;
                        }
                    }
                    Motion::Via { points, mode } => {
                        for p in points {
                            write!(f, " VIA {}", p.mode.word())?;
                            if p.speed.is_some() {
                                f.write_str(" VITESSE")?;
                            }
                            if p.duration.is_some() {
                                f.write_str(" DUREE")?;
                            }
                        }
                        write!(f, " A {}", mode.word())?;
                    }
                    Motion::Circle { tangent, .. } => {
                        f.write_str(" SUIVANT CERCLE")?;
                        if *tangent {
                            f.write_str(" TANGENT")?;
                        }
                    }
                    Motion::Follow(Table::File(name)) => write!(f, " SUIVANT {name}")?,
                    Motion::Follow(Table::Path(path)) => write!(f, " SUIVANT \"{path}\"")?,
                }
            }
            Statement::Speed { .. } => write!(f, "{immediate} VITESSE")?,
            Statement::Gripper { action, .. } => {
                if let Grip::Spread { relative, .. } = action {
                    f.write_str(if *relative { " DE" } else { " A" })?;
                }
                write!(f, "{immediate} PINCE")?
            }
            Statement::Actuate { .. } => write!(f, "{immediate} OUTIL")?,
            Statement::StopRobot { .. } => f.write_str(" ROBOT")?,
            Statement::StopTool { .. } => f.write_str(" OUTIL")?,
            Statement::Enable { name } | Statement::Disable { name } => write!(f, " {name}")?,
            Statement::Send { to, ty } => match ty {
                Some(t) => write!(f, " {} A {to}", t.keyword())?,
                None => write!(f, " SIGNAL A {to}")?,
            },
            Statement::Receive { from, ty } => match ty {
                Some(t) => write!(f, " {} DE {from}", t.keyword())?,
                None => write!(f, " SIGNAL DE {from}")?,
            },
            Statement::Cobegin { labels } => {
                write!(f, " {} blocks", self.blocks.len())?;
                for l in labels.iter().filter(|l| !l.is_empty()) {
                    write!(f, " {l}")?;
                }
            }
            Statement::Manual { .. } | Statement::When { .. } => {}
        }
        for (on, word) in [
            (self.speed.is_some(), " VITESSE"),
            (self.duration.is_some(), " DUREE"),
            (self.until.is_some(), " JUSQUA"),
            (self.frequency.is_some(), " FREQUENCE"),
        ] {
            if on {
                f.write_str(word)?;
            }
        }
        for _ in &self.when {
            f.write_str(" QUAND")?;
        }
        if self.no_wait {
            f.write_str(" SANS ATTENTE")?;
        }
        Ok(())
    }
}
