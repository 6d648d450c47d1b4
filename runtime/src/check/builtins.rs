//! Predeclared names: unit constants, built-in functions, state variables
//! and sensor functions (lm.md §2, §6), with their English aliases.

use super::types::Type;

/// A predeclared REEL or VECTEUR/TRSF constant. A user declaration may
/// shadow it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Constant {
    Mm,
    Cm,
    M,
    S,
    Ms,
    Mn,
    N,
    Kg,
    Rd,
    Dg,
    Pi,
    Vx,
    Vy,
    Vz,
    Id,
}

impl Constant {
    pub fn lookup(name: &str) -> Option<Constant> {
        Some(match name {
            "MM" => Constant::Mm,
            "CM" => Constant::Cm,
            "M" => Constant::M,
            "S" => Constant::S,
            "MS" => Constant::Ms,
            "MN" => Constant::Mn,
            "N" => Constant::N,
            "KG" => Constant::Kg,
            "RD" => Constant::Rd,
            "DG" => Constant::Dg,
            "PI" => Constant::Pi,
            "VX" => Constant::Vx,
            "VY" => Constant::Vy,
            "VZ" => Constant::Vz,
            "ID" => Constant::Id,
            _ => return None,
        })
    }

    pub fn ty(self) -> Type {
        match self {
            Constant::Vx | Constant::Vy | Constant::Vz => Type::Vecteur,
            Constant::Id => Type::Trsf,
            _ => Type::Reel,
        }
    }

    /// The value of a REEL constant in internal units (mm, s, rad, N, kg).
    pub fn real_value(self) -> Option<f64> {
        use std::f64::consts::PI;
        Some(match self {
            Constant::Mm | Constant::S | Constant::N | Constant::Kg | Constant::Rd => 1.0,
            Constant::Cm => 10.0,
            Constant::M => 1000.0,
            Constant::Ms => 0.001,
            Constant::Mn => 60.0,
            Constant::Dg => PI / 180.0,
            Constant::Pi => PI,
            _ => return None,
        })
    }
}

/// A built-in function or a state variable / sensor function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    // numbers
    Ree,
    Ent,
    Abs,
    Sqrt,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Exp,
    Ln,
    Atan2,
    Min,
    Max,
    // vectors
    Vect,
    Ps,
    Pv,
    Long,
    Unit,
    CompX,
    CompY,
    CompZ,
    // transforms
    Translat,
    Rot,
    Trsf,
    Inv,
    VectTrsl,
    Distance,
    Angle,
    // files
    Fdf,
    // state variables and sensors
    Station,
    Robot,
    Fx,
    Fy,
    Fz,
    Mx,
    My,
    Mz,
    Force,
    Vision,
    TempsDepl,
    EnDepl,
    EnAct,
    Ecart,
    Pression,
    Axe,
    Temps,
    Contact,
    SignBoo,
    SignEnt,
    SignRee,
    SignVec,
    SignTrsf,
}

impl Builtin {
    pub fn lookup(name: &str) -> Option<Builtin> {
        use Builtin::*;
        Some(match name {
            "REE" => Ree,
            "ENT" => Ent,
            "ABS" => Abs,
            "SQRT" => Sqrt,
            "SIN" => Sin,
            "COS" => Cos,
            "TAN" => Tan,
            "ASIN" => Asin,
            "ACOS" => Acos,
            "ATAN" => Atan,
            "EXP" => Exp,
            "LN" => Ln,
            "ATAN2" => Atan2,
            "MIN" => Min,
            "MAX" => Max,
            "VECT" => Vect,
            "PS" => Ps,
            "PV" => Pv,
            "LONG" => Long,
            "UNIT" => Unit,
            "COMPX" => CompX,
            "COMPY" => CompY,
            "COMPZ" => CompZ,
            "TRANSLAT" => Translat,
            "ROT" => Rot,
            "TRSF" => Trsf,
            "INV" => Inv,
            "VECT_TRSL" => VectTrsl,
            "DISTANCE" => Distance,
            "ANGLE" => Angle,
            "FDF" | "EOF" => Fdf,
            "STATION" => Station,
            "ROBOT" => Robot,
            "FX" => Fx,
            "FY" => Fy,
            "FZ" => Fz,
            "MX" => Mx,
            "MY" => My,
            "MZ" => Mz,
            "FORCE" => Force,
            "VISION" => Vision,
            "TEMPS_DEPL" | "MOVE_TIME" => TempsDepl,
            "EN_DEPL" | "IN_MOTION" => EnDepl,
            "EN_ACT" | "TOOL_ACTIVE" => EnAct,
            "ECART" | "OPENING" => Ecart,
            "PRESSION" | "GRIP_FORCE" => Pression,
            "AXE" => Axe,
            "TEMPS" | "TIME" => Temps,
            "CONTACT" => Contact,
            "SIGN_BOO" => SignBoo,
            "SIGN_ENT" => SignEnt,
            "SIGN_REE" => SignRee,
            "SIGN_VEC" => SignVec,
            "SIGN_TRSF" => SignTrsf,
            _ => return None,
        })
    }

    /// The French and English names of a name with an English alias.
    pub fn aliases(name: &str) -> Option<(&'static str, &'static str)> {
        Some(match name {
            "FDF" | "EOF" => ("FDF", "EOF"),
            "TEMPS_DEPL" | "MOVE_TIME" => ("TEMPS_DEPL", "MOVE_TIME"),
            "EN_DEPL" | "IN_MOTION" => ("EN_DEPL", "IN_MOTION"),
            "EN_ACT" | "TOOL_ACTIVE" => ("EN_ACT", "TOOL_ACTIVE"),
            "ECART" | "OPENING" => ("ECART", "OPENING"),
            "PRESSION" | "GRIP_FORCE" => ("PRESSION", "GRIP_FORCE"),
            "TEMPS" | "TIME" => ("TEMPS", "TIME"),
            _ => return None,
        })
    }

    /// A state variable (read-only, re-read at every use, ETAT-passable).
    pub fn is_state(self) -> bool {
        use Builtin::*;
        matches!(
            self,
            Station
                | Robot
                | Fx
                | Fy
                | Fz
                | Mx
                | My
                | Mz
                | Force
                | Vision
                | TempsDepl
                | EnDepl
                | EnAct
                | Ecart
                | Pression
                | Axe
                | Temps
                | Contact
                | SignBoo
                | SignEnt
                | SignRee
                | SignVec
                | SignTrsf
        )
    }

    /// Reads the force or contact sensing of a robot: a motion guarded by
    /// such a condition expects contacts (cell.md, collisions).
    pub fn reads_contact(self) -> bool {
        use Builtin::*;
        matches!(
            self,
            Fx | Fy | Fz | Mx | My | Mz | Force | Contact | Pression
        )
    }

    /// May stand without parentheses (then its robot index is 1).
    pub fn callable_bare(self) -> bool {
        use Builtin::*;
        matches!(
            self,
            Station
                | Robot
                | Fx
                | Fy
                | Fz
                | Mx
                | My
                | Mz
                | TempsDepl
                | EnDepl
                | EnAct
                | Ecart
                | Pression
                | Temps
                | Contact
        )
    }

    /// The result type for these argument types, or what was expected.
    pub fn check(self, args: &[Type]) -> Result<Type, String> {
        use Builtin::*;
        use Type as T;
        let n = args.len();
        let num = |i: usize| args[i].is_numeric();
        let int = |i: usize| args[i].fits(&T::Entier);
        let vec = |i: usize| args[i].fits(&T::Vecteur);
        let tr = |i: usize| args[i].is_transform();
        let frame = |i: usize| args[i].is_transform();
        let arity = |want: &[usize], what: &str| -> Result<(), String> {
            if want.contains(&n) {
                Ok(())
            } else {
                Err(format!(
                    "expects {what}, given {n} argument{}",
                    if n == 1 { "" } else { "s" }
                ))
            }
        };
        let all_int = args.iter().all(|t| matches!(t, T::Entier));
        match self {
            Ree => {
                arity(&[1], "one ENTIER")?;
                ok(int(0), T::Reel, "an ENTIER")
            }
            Ent => {
                arity(&[1], "one REEL")?;
                ok(num(0), T::Entier, "a number")
            }
            Abs => {
                arity(&[1], "one number")?;
                ok(
                    num(0),
                    if all_int { T::Entier } else { T::Reel },
                    "a number",
                )
            }
            Sqrt | Sin | Cos | Tan | Asin | Acos | Atan | Exp | Ln => {
                arity(&[1], "one number")?;
                ok(num(0), T::Reel, "a number")
            }
            Atan2 => {
                arity(&[2], "two numbers (y, x)")?;
                ok(num(0) && num(1), T::Reel, "two numbers")
            }
            Min | Max => {
                arity(&[2], "two numbers")?;
                ok(
                    num(0) && num(1),
                    if all_int { T::Entier } else { T::Reel },
                    "two numbers",
                )
            }
            Vect => {
                arity(&[3], "three numbers (x, y, z)")?;
                ok(num(0) && num(1) && num(2), T::Vecteur, "three numbers")
            }
            Ps => {
                arity(&[2], "two VECTEUR")?;
                ok(vec(0) && vec(1), T::Reel, "two VECTEUR")
            }
            Pv => {
                arity(&[2], "two VECTEUR")?;
                ok(vec(0) && vec(1), T::Vecteur, "two VECTEUR")
            }
            Long => {
                arity(&[1], "one VECTEUR")?;
                ok(vec(0), T::Reel, "a VECTEUR")
            }
            Unit => {
                arity(&[1], "one VECTEUR")?;
                ok(vec(0), T::Vecteur, "a VECTEUR")
            }
            CompX | CompY | CompZ => {
                arity(&[1], "one VECTEUR")?;
                ok(vec(0), T::Reel, "a VECTEUR")
            }
            Translat => {
                arity(&[1, 2], "a VECTEUR and optionally a length")?;
                ok(
                    vec(0) && (n == 1 || num(1)),
                    T::Trsf,
                    "(VECTEUR) or (VECTEUR, REEL)",
                )
            }
            Rot => {
                arity(&[2], "an axis VECTEUR and an angle")?;
                ok(vec(0) && num(1), T::Trsf, "(VECTEUR, REEL)")
            }
            Trsf => {
                arity(&[6], "six numbers (x, y, z, psi, theta, phi)")?;
                ok(args.iter().all(Type::is_numeric), T::Trsf, "six numbers")
            }
            Inv => {
                arity(&[1], "one TRSF")?;
                ok(tr(0), T::Trsf, "a TRSF")
            }
            VectTrsl => {
                arity(&[1], "one TRSF")?;
                ok(tr(0), T::Vecteur, "a TRSF")
            }
            Distance | Angle => {
                arity(&[2], "two frames")?;
                ok(frame(0) && frame(1), T::Reel, "two REPERE or TRSF")
            }
            Fdf => {
                arity(&[1], "one FICHIER")?;
                ok(args[0].fits(&T::Fichier), T::Booleen, "a FICHIER")
            }
            Station => {
                arity(&[0], "no argument")?;
                Ok(T::Repere)
            }
            Robot => {
                arity(&[0, 1], "the robot's number")?;
                ok(n == 0 || int(0), T::Repere, "an ENTIER robot number")
            }
            Fx | Fy | Fz | Mx | My | Mz | TempsDepl | Ecart | Pression => {
                arity(&[0, 1], "the robot's number")?;
                ok(n == 0 || int(0), T::Reel, "an ENTIER robot number")
            }
            EnDepl | EnAct | Contact => {
                arity(&[0, 1], "the robot's number")?;
                ok(n == 0 || int(0), T::Booleen, "an ENTIER robot number")
            }
            Force => {
                arity(&[2, 3], "([robot,] vector, frame)")?;
                let off = n - 2;
                ok(
                    (off == 0 || int(0)) && vec(off) && frame(off + 1),
                    T::Reel,
                    "([ENTIER,] VECTEUR, REPERE)",
                )
            }
            Vision => {
                arity(&[1, 2], "(object, camera) or (sensor)")?;
                ok(
                    args.iter().all(|t| t.fits(&T::Entier)),
                    T::Trsf,
                    "ENTIER numbers",
                )
            }
            Axe => {
                arity(&[1, 2], "(joint [, robot])")?;
                ok(
                    args.iter().all(|t| t.fits(&T::Entier)),
                    T::Reel,
                    "ENTIER numbers",
                )
            }
            Temps => {
                arity(&[0], "no argument")?;
                Ok(T::Reel)
            }
            SignBoo | SignEnt | SignRee | SignVec | SignTrsf => {
                arity(&[1], "one channel number")?;
                let t = match self {
                    SignBoo => T::Booleen,
                    SignEnt => T::Entier,
                    SignRee => T::Reel,
                    SignVec => T::Vecteur,
                    _ => T::Trsf,
                };
                ok(int(0), t, "an ENTIER channel number")
            }
        }
    }
}

fn ok(cond: bool, t: Type, expected: &str) -> Result<Type, String> {
    if cond {
        Ok(t)
    } else {
        Err(format!("expects {expected}"))
    }
}
