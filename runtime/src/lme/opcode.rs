//! The LM-E operations: each one's family (the word's top 4 bits), its
//! number within the family, its mnemonic and what its operand names.
//!
//! Type suffixes: `I` ENTIER, `R` REEL, `B` BOOLEEN, `V` VECTEUR, `T` TRSF,
//! `F` REPERE, `Fi` FICHIER, `Arr` an array descriptor. Scopes: `L` a local
//! (number relative to the unit's base register for that type), `G` a
//! global (entry of the unit's global table), `A` an `ADR` parameter (local
//! reference slot), `E` an `ETAT` parameter.
//!
//! The machine has a scalar stack (ENTIER, REEL, BOOLEEN), a vector stack, a
//! transform stack and an address stack; every operation knows statically
//! which it pops and pushes, so no value carries a type tag.

use std::sync::OnceLock;

/// The word's top 4 bits (thesis ch. 2 §2.2; the "diverses" family is split
/// into assignment, operators and built-in functions).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum Family {
    /// empilage: values of variables and constants
    Push = 0,
    /// empilage d'adresses: variables, array elements, frames, files
    Addr = 1,
    /// affectation
    Store = 2,
    /// arithmetic, comparison and logic operators
    Oper = 3,
    /// built-in functions and constants
    Builtin = 4,
    /// contrôle: branches, calls, returns, loops
    Control = 5,
    /// déplacements et actions d'outils
    Motion = 6,
    /// entrées/sorties terminal et fichiers
    Io = 7,
    /// communication avec l'environnement: world model, sensors, channels
    Env = 8,
    /// test des conditions d'arrêt (JUSQUA, QUAND)
    Stop = 9,
    /// diverses: parallel blocks and messages
    Misc = 10,
}

impl Family {
    pub fn name(self) -> &'static str {
        match self {
            Family::Push => "push",
            Family::Addr => "address",
            Family::Store => "store",
            Family::Oper => "operator",
            Family::Builtin => "builtin",
            Family::Control => "control",
            Family::Motion => "motion",
            Family::Io => "io",
            Family::Env => "environment",
            Family::Stop => "stop-test",
            Family::Misc => "misc",
        }
    }
}

/// What an operation's operand is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArgKind {
    None,
    /// variable number relative to the base register of its type
    Local,
    /// entry of the unit's global table
    Global,
    /// entry of the unit's constant table
    Const,
    /// entry of the unit's branch table
    Branch,
    /// entry of the unit's call table
    Call,
    /// entry of the unit's motion-descriptor table
    Desc,
    /// a small count
    Count,
    /// a [`Sensor`] number
    Sensor,
}

macro_rules! opcodes {
    ($( $name:ident = $fam:ident $sub:literal $mn:literal $arg:ident ; )*) => {
        /// One LM-E operation; its value is `family << 6 | number`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(u16)]
        pub enum Opcode {
            $( $name = ((Family::$fam as u16) << 6) | $sub, )*
        }

        impl Opcode {
            pub const ALL: &'static [Opcode] = &[ $( Opcode::$name, )* ];

            pub fn mnemonic(self) -> &'static str {
                match self { $( Opcode::$name => $mn, )* }
            }

            pub fn arg_kind(self) -> ArgKind {
                match self { $( Opcode::$name => ArgKind::$arg, )* }
            }

            pub fn family(self) -> Family {
                match self { $( Opcode::$name => Family::$fam, )* }
            }
        }
    };
}

opcodes! {
    PushK = Push 0 "PUSHK" Const;
    LdLI = Push 1 "LDL.I" Local;
    LdLR = Push 2 "LDL.R" Local;
    LdLB = Push 3 "LDL.B" Local;
    LdLV = Push 4 "LDL.V" Local;
    LdLT = Push 5 "LDL.T" Local;
    LdLF = Push 6 "LDL.F" Local;
    LdGI = Push 7 "LDG.I" Global;
    LdGR = Push 8 "LDG.R" Global;
    LdGB = Push 9 "LDG.B" Global;
    LdGV = Push 10 "LDG.V" Global;
    LdGT = Push 11 "LDG.T" Global;
    LdGF = Push 12 "LDG.F" Global;
    LdAI = Push 13 "LDA.I" Local;
    LdAR = Push 14 "LDA.R" Local;
    LdAB = Push 15 "LDA.B" Local;
    LdAV = Push 16 "LDA.V" Local;
    LdAT = Push 17 "LDA.T" Local;
    LdAF = Push 18 "LDA.F" Local;
    LdEI = Push 19 "LDE.I" Local;
    LdER = Push 20 "LDE.R" Local;
    LdEB = Push 21 "LDE.B" Local;
    LdEV = Push 22 "LDE.V" Local;
    LdET = Push 23 "LDE.T" Local;
    LdInd = Push 24 "LDIND" Count;
    LdEF = Push 25 "LDE.F" Local;

    AdLI = Addr 0 "ADL.I" Local;
    AdLR = Addr 1 "ADL.R" Local;
    AdLB = Addr 2 "ADL.B" Local;
    AdLV = Addr 3 "ADL.V" Local;
    AdLT = Addr 4 "ADL.T" Local;
    AdLF = Addr 5 "ADL.F" Local;
    AdLFi = Addr 6 "ADL.FI" Local;
    AdLArr = Addr 7 "ADL.ARR" Local;
    AdGI = Addr 8 "ADG.I" Global;
    AdGR = Addr 9 "ADG.R" Global;
    AdGB = Addr 10 "ADG.B" Global;
    AdGV = Addr 11 "ADG.V" Global;
    AdGT = Addr 12 "ADG.T" Global;
    AdGF = Addr 13 "ADG.F" Global;
    AdGFi = Addr 14 "ADG.FI" Global;
    AdGArr = Addr 15 "ADG.ARR" Global;
    AdA = Addr 16 "ADA" Local;
    AdAArr = Addr 17 "ADA.ARR" Local;
    AdAFi = Addr 18 "ADA.FI" Local;
    AdE = Addr 19 "ADE" Local;
    AdX = Addr 20 "ADX" Count;
    AdRobot = Addr 21 "ADROBOT" None;
    AdStation = Addr 22 "ADSTATION" None;
    AdState = Addr 23 "ADSTATE" Sensor;
    AdToState = Addr 24 "ADTOSTATE" None;

    StLI = Store 0 "STL.I" Local;
    StLR = Store 1 "STL.R" Local;
    StLB = Store 2 "STL.B" Local;
    StLV = Store 3 "STL.V" Local;
    StLT = Store 4 "STL.T" Local;
    StGI = Store 5 "STG.I" Global;
    StGR = Store 6 "STG.R" Global;
    StGB = Store 7 "STG.B" Global;
    StGV = Store 8 "STG.V" Global;
    StGT = Store 9 "STG.T" Global;
    StInd = Store 10 "STIND" Count;

    AddI = Oper 0 "ADD.I" None;
    SubI = Oper 1 "SUB.I" None;
    MulI = Oper 2 "MUL.I" None;
    DivI = Oper 3 "DIV.I" None;
    NegI = Oper 4 "NEG.I" None;
    AddR = Oper 5 "ADD.R" None;
    SubR = Oper 6 "SUB.R" None;
    MulR = Oper 7 "MUL.R" None;
    DivR = Oper 8 "DIV.R" None;
    NegR = Oper 9 "NEG.R" None;
    I2R = Oper 10 "I2R" None;
    EqI = Oper 11 "EQ.I" None;
    NeI = Oper 12 "NE.I" None;
    LtI = Oper 13 "LT.I" None;
    LeI = Oper 14 "LE.I" None;
    GtI = Oper 15 "GT.I" None;
    GeI = Oper 16 "GE.I" None;
    EqR = Oper 17 "EQ.R" None;
    NeR = Oper 18 "NE.R" None;
    LtR = Oper 19 "LT.R" None;
    LeR = Oper 20 "LE.R" None;
    GtR = Oper 21 "GT.R" None;
    GeR = Oper 22 "GE.R" None;
    EqB = Oper 23 "EQ.B" None;
    NeB = Oper 24 "NE.B" None;
    And = Oper 25 "AND" None;
    Or = Oper 26 "OR" None;
    Not = Oper 27 "NOT" None;
    AddV = Oper 28 "ADD.V" None;
    SubV = Oper 29 "SUB.V" None;
    NegV = Oper 30 "NEG.V" None;
    MulRV = Oper 31 "MUL.RV" None;
    DivVR = Oper 32 "DIV.VR" None;
    MulTT = Oper 33 "MUL.TT" None;
    MulTV = Oper 34 "MUL.TV" None;
    EqV = Oper 35 "EQ.V" None;
    NeV = Oper 36 "NE.V" None;

    Ent = Builtin 0 "ENT" None;
    AbsI = Builtin 1 "ABS.I" None;
    AbsR = Builtin 2 "ABS.R" None;
    Sqrt = Builtin 3 "SQRT" None;
    Sin = Builtin 4 "SIN" None;
    Cos = Builtin 5 "COS" None;
    Tan = Builtin 6 "TAN" None;
    Asin = Builtin 7 "ASIN" None;
    Acos = Builtin 8 "ACOS" None;
    Atan = Builtin 9 "ATAN" None;
    Exp = Builtin 10 "EXP" None;
    Ln = Builtin 11 "LN" None;
    Atan2 = Builtin 12 "ATAN2" None;
    MinI = Builtin 13 "MIN.I" None;
    MaxI = Builtin 14 "MAX.I" None;
    MinR = Builtin 15 "MIN.R" None;
    MaxR = Builtin 16 "MAX.R" None;
    Vect = Builtin 17 "VECT" None;
    Ps = Builtin 18 "PS" None;
    Pv = Builtin 19 "PV" None;
    Long = Builtin 20 "LONG" None;
    UnitV = Builtin 21 "UNIT" None;
    CompX = Builtin 22 "COMPX" None;
    CompY = Builtin 23 "COMPY" None;
    CompZ = Builtin 24 "COMPZ" None;
    TranslatVD = Builtin 25 "TRANSLAT.VD" None;
    TranslatV = Builtin 26 "TRANSLAT.V" None;
    Rot = Builtin 27 "ROT" None;
    Trsf6 = Builtin 28 "TRSF" None;
    Inv = Builtin 29 "INV" None;
    VectTrsl = Builtin 30 "VECT_TRSL" None;
    Distance = Builtin 31 "DISTANCE" None;
    Angle = Builtin 32 "ANGLE" None;
    PushVX = Builtin 33 "VX" None;
    PushVY = Builtin 34 "VY" None;
    PushVZ = Builtin 35 "VZ" None;
    PushId = Builtin 36 "ID" None;

    Br = Control 0 "BR" Branch;
    Brf = Control 1 "BRF" Branch;
    Brt = Control 2 "BRT" Branch;
    Call = Control 3 "CALL" Call;
    Ret = Control 4 "RET" None;
    RetF = Control 5 "RETF" None;
    Halt = Control 6 "HALT" None;
    ForTestI = Control 7 "FORTEST.I" None;
    ForTestR = Control 8 "FORTEST.R" None;
    Yield = Control 9 "YIELD" None;
    CycEnd = Control 10 "CYCEND" Branch;
    NoReturn = Control 11 "NORETURN" None;

    Deplacer = Motion 0 "DEPLACER" Desc;
    Fixer = Motion 1 "FIXER" Desc;
    Pince = Motion 2 "PINCE" Desc;
    Actionner = Motion 3 "ACTIONNER" Desc;
    Arreter = Motion 4 "ARRETER" Desc;
    Manuel = Motion 5 "MANUEL" Desc;

    WrI = Io 0 "WR.I" None;
    WrR = Io 1 "WR.R" None;
    WrB = Io 2 "WR.B" None;
    WrV = Io 3 "WR.V" None;
    WrT = Io 4 "WR.T" None;
    WrS = Io 5 "WR.S" Const;
    WrEnd = Io 6 "WREND" None;
    WrFile = Io 7 "WRFILE" None;
    WrChan = Io 8 "WRCHAN" Count;
    WrSimul = Io 9 "WRSIMUL" None;
    RdI = Io 10 "RD.I" None;
    RdR = Io 11 "RD.R" None;
    RdB = Io 12 "RD.B" None;
    RdV = Io 13 "RD.V" None;
    RdT = Io 14 "RD.T" None;
    RdF = Io 15 "RD.F" None;
    RdFile = Io 16 "RDFILE" None;
    RdChan = Io 17 "RDCHAN" Count;
    RdEnd = Io 18 "RDEND" None;
    Rewind = Io 19 "REWIND" None;
    Fdf = Io 20 "FDF" None;

    Lier = Env 0 "LIER" Count;
    Delier = Env 1 "DELIER" Count;
    Sensor = Env 2 "SENSOR" Sensor;
    Temps = Env 3 "TEMPS" None;

    StopTest = Stop 0 "STOPTEST" None;
    WhenTest = Stop 1 "WHENTEST" None;

    Parallel = Misc 0 "PARALLEL" Desc;
}

impl Opcode {
    /// The operation whose value (`family << 6 | number`) is `code`.
    pub fn from_code(code: u16) -> Option<Opcode> {
        static TABLE: OnceLock<Vec<Option<Opcode>>> = OnceLock::new();
        let table = TABLE.get_or_init(|| {
            let mut t = vec![None; 1 << 10];
            for &op in Opcode::ALL {
                t[op as usize] = Some(op);
            }
            t
        });
        table.get(code as usize).copied().flatten()
    }
}

/// Sensors and state variables read through the environment (lm.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Sensor {
    Robot = 0,
    Fx = 1,
    Fy = 2,
    Fz = 3,
    Mx = 4,
    My = 5,
    Mz = 6,
    Force = 7,
    VisionObj = 8,
    Vision = 9,
    TempsDepl = 10,
    EnDepl = 11,
    EnAct = 12,
    Ecart = 13,
    Pression = 14,
    Axe = 15,
    Contact = 16,
    SignBoo = 17,
    SignEnt = 18,
    SignRee = 19,
    SignVec = 20,
    SignTrsf = 21,
    /// The clock (`TEMPS`) and the fixed frame (`STATION`) as ETAT
    /// arguments: the VM reads them itself, they never reach the host.
    Temps = 22,
    Station = 23,
}

impl Sensor {
    pub const ALL: &'static [Sensor] = &[
        Sensor::Robot,
        Sensor::Fx,
        Sensor::Fy,
        Sensor::Fz,
        Sensor::Mx,
        Sensor::My,
        Sensor::Mz,
        Sensor::Force,
        Sensor::VisionObj,
        Sensor::Vision,
        Sensor::TempsDepl,
        Sensor::EnDepl,
        Sensor::EnAct,
        Sensor::Ecart,
        Sensor::Pression,
        Sensor::Axe,
        Sensor::Contact,
        Sensor::SignBoo,
        Sensor::SignEnt,
        Sensor::SignRee,
        Sensor::SignVec,
        Sensor::SignTrsf,
        Sensor::Temps,
        Sensor::Station,
    ];

    pub fn from_code(code: u32) -> Option<Sensor> {
        Sensor::ALL.get(code as usize).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            Sensor::Robot => "ROBOT",
            Sensor::Fx => "FX",
            Sensor::Fy => "FY",
            Sensor::Fz => "FZ",
            Sensor::Mx => "MX",
            Sensor::My => "MY",
            Sensor::Mz => "MZ",
            Sensor::Force => "FORCE",
            Sensor::VisionObj => "VISION",
            Sensor::Vision => "VISION",
            Sensor::TempsDepl => "TEMPS_DEPL",
            Sensor::EnDepl => "EN_DEPL",
            Sensor::EnAct => "EN_ACT",
            Sensor::Ecart => "ECART",
            Sensor::Pression => "PRESSION",
            Sensor::Axe => "AXE",
            Sensor::Contact => "CONTACT",
            Sensor::SignBoo => "SIGN_BOO",
            Sensor::SignEnt => "SIGN_ENT",
            Sensor::SignRee => "SIGN_REE",
            Sensor::SignVec => "SIGN_VEC",
            Sensor::SignTrsf => "SIGN_TRSF",
            Sensor::Temps => "TEMPS",
            Sensor::Station => "STATION",
        }
    }

    /// How many ENTIER arguments (robot index, joint, channel…) the sensor
    /// pops from the scalar stack; FORCE also pops a vector and a frame.
    pub fn int_args(self) -> usize {
        match self {
            Sensor::Axe | Sensor::VisionObj => 2,
            Sensor::Temps | Sensor::Station => 0,
            _ => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_opcode_has_a_distinct_code_that_decodes_to_it() {
        let mut seen = std::collections::HashSet::new();
        for &op in Opcode::ALL {
            assert!(seen.insert(op as u16), "{op:?} reuses a code");
            assert!((op as u16) < 1 << 10);
            assert_eq!(Opcode::from_code(op as u16), Some(op));
            assert_eq!((op as u16) >> 6, op.family() as u16);
        }
    }
}
