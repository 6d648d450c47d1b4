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

    /// What the constant is (the hover text of `lm lsp`).
    pub fn doc(self) -> &'static str {
        match self {
            Constant::Mm => "MM: the millimetre, 1 (lengths are in mm)",
            Constant::Cm => "CM: the centimetre, 10 mm",
            Constant::M => "M: the metre, 1000 mm",
            Constant::S => "S: the second, 1 (times are in s)",
            Constant::Ms => "MS: the millisecond, 0.001 s",
            Constant::Mn => "MN: the minute, 60 s",
            Constant::N => "N: the newton, 1 (forces are in N)",
            Constant::Kg => "KG: the kilogram, 1",
            Constant::Rd => "RD: the radian, 1 (angles are in rad)",
            Constant::Dg => "DG: the degree, π/180 rad",
            Constant::Pi => "PI: π",
            Constant::Vx => "VX: the unit vector along x, VECT(1, 0, 0)",
            Constant::Vy => "VY: the unit vector along y, VECT(0, 1, 0)",
            Constant::Vz => "VZ: the unit vector along z, VECT(0, 0, 1)",
            Constant::Id => "ID: the identity transform",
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

    /// How it is called and what it gives (lm.md §6): the hover text of
    /// `lm lsp` and the manual's table. Units: mm, rad, s, N, kg.
    pub fn doc(self) -> &'static str {
        use Builtin::*;
        match self {
            Ree => "REE(i): the ENTIER i as a REEL",
            Ent => "ENT(x): x truncated toward zero, an ENTIER",
            Abs => "ABS(x): absolute value (ENTIER when x is ENTIER, else REEL)",
            Sqrt => "SQRT(x): square root (a runtime error below 0)",
            Sin => "SIN(a): sine of a (rad)",
            Cos => "COS(a): cosine of a (rad)",
            Tan => "TAN(a): tangent of a (rad)",
            Asin => "ASIN(x): arc sine (rad)",
            Acos => "ACOS(x): arc cosine (rad)",
            Atan => "ATAN(x): arc tangent (rad)",
            Exp => "EXP(x): e to the power x",
            Ln => "LN(x): natural logarithm (a runtime error at 0 and below)",
            Atan2 => "ATAN2(y, x): the angle of the point (x, y) (rad, in ]-π, π])",
            Min => "MIN(a, b): the smaller (ENTIER when both are ENTIER, else REEL)",
            Max => "MAX(a, b): the larger (ENTIER when both are ENTIER, else REEL)",
            Vect => "VECT(x, y, z): the VECTEUR of these components (mm)",
            Ps => "PS(v, w): dot product of two VECTEUR",
            Pv => "PV(v, w): cross product of two VECTEUR",
            Long => "LONG(v): the length (norm) of v",
            Unit => "UNIT(v): the unit vector along v",
            CompX => "COMPX(v): the x component of v",
            CompY => "COMPY(v): the y component of v",
            CompZ => "COMPZ(v): the z component of v",
            Translat => {
                "TRANSLAT(v, d): translation of length d along the unit vector of v; TRANSLAT(v): translation by v"
            }
            Rot => "ROT(v, a): rotation of a (rad) about the axis v through the origin",
            Trsf => {
                "TRSF(x, y, z, psi, theta, phi) = TRANSLAT(VECT(x,y,z)) * ROT(VZ,psi) * ROT(VY,theta) * ROT(VX,phi)"
            }
            Inv => "INV(t): the inverse transform",
            VectTrsl => "VECT_TRSL(t): the translation part of t, a VECTEUR",
            Distance => "DISTANCE(r1, r2): the distance between the origins of two frames (mm)",
            Angle => {
                "ANGLE(r1, r2): the angle (rad, in [0, π]) of the rotation between two orientations"
            }
            Fdf => "FDF(f) (English EOF(f)): whether the file f is exhausted",
            Station => "STATION: the reference frame, identity (state variable, REPERE)",
            Robot => "ROBOT(i): the useful end of robot i, flange × tool (state variable, REPERE)",
            Fx => "FX(i): force (N) measured by robot i along the x axis of ROBOT(i)",
            Fy => "FY(i): force (N) measured by robot i along the y axis of ROBOT(i)",
            Fz => "FZ(i): force (N) measured by robot i along the z axis of ROBOT(i)",
            Mx => "MX(i): torque (N·mm) about the x axis of ROBOT(i)",
            My => "MY(i): torque (N·mm) about the y axis of ROBOT(i)",
            Mz => "MZ(i): torque (N·mm) about the z axis of ROBOT(i)",
            Force => "FORCE(i, v, r): force component along the vector v expressed in the frame r",
            Vision => {
                "VISION(nobj, k): pose of object nobj in STATION located by camera k; VISION(k): the pose sensor k reports now"
            }
            TempsDepl => {
                "TEMPS_DEPL(i) (English MOVE_TIME): seconds since the start of robot i's last motion"
            }
            EnDepl => "EN_DEPL(i) (English IN_MOTION): whether robot i is moving",
            EnAct => "EN_ACT(i) (English TOOL_ACTIVE): whether robot i's tool is acting",
            Ecart => "ECART(i) (English OPENING): the gripper opening of robot i (mm)",
            Pression => "PRESSION(i) (English GRIP_FORCE): the grip force of robot i (N)",
            Axe => "AXE(j, i): the current value of joint j of robot i (rad or mm)",
            Temps => "TEMPS (English TIME): executive time (s) since the program started",
            Contact => "CONTACT(i): whether robot i's virtual touch sensor reports contact",
            SignBoo => "SIGN_BOO(ch): read the BOOLEEN of ESVOIE channel ch",
            SignEnt => "SIGN_ENT(ch): read the ENTIER of ESVOIE channel ch",
            SignRee => "SIGN_REE(ch): read the REEL of ESVOIE channel ch",
            SignVec => "SIGN_VEC(ch): read the VECTEUR of ESVOIE channel ch",
            SignTrsf => "SIGN_TRSF(ch): read the TRSF of ESVOIE channel ch",
        }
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
