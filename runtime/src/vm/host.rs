//! The VM's window on the physical world: physical statements and sensors
//! are handed to a [`Host`] (the motion executive), which answers with the
//! executive time they took and the robots' new poses.

use super::error::ErrorKind;
use crate::lme::opcode::Sensor;
use crate::lme::MotionDesc;
use crate::math::{Iso3, Vec3};

/// A physical statement with the operands the VM popped, in source order.
#[derive(Clone, Debug)]
pub struct PhysicalRequest<'a> {
    /// what the statement is and where its operands are (its `Display`
    /// names it in messages, e.g. `DEPLACER AXE A DE VITESSE`)
    pub desc: &'a MotionDesc,
    /// ENTIER, REEL and BOOLEEN operands as reals (codegen converts ENTIER
    /// operands of physical statements to REEL), indexed by the
    /// descriptor's slots
    pub scalars: &'a [f64],
    pub vectors: &'a [Vec3],
    pub transforms: &'a [Iso3],
    /// frame operands: the robot whose state frame is in the operand's solid
    /// (`Some(i)`, 1-based), or `None` for a frame not carried by a robot
    pub frames: &'a [Option<u32>],
    /// the frame operands' poses in STATION (`None`: not yet positioned)
    pub frame_poses: &'a [Option<Iso3>],
    /// the table file of `DEPLACER … SUIVANT "path"` or `SUIVANT f`,
    /// resolved by the program's file policy (lm.md §3)
    pub table: Option<std::path::PathBuf>,
    /// the statement's source line
    pub line: u32,
    /// executive time when the statement starts [s]
    pub now: f64,
}

impl PhysicalRequest<'_> {
    /// The scalar operand in `slot`, if the descriptor names one.
    pub fn scalar(&self, slot: Option<crate::lme::motion::Slot>) -> Option<f64> {
        slot.and_then(|s| self.scalars.get(s as usize).copied())
    }

    /// The statement's keyword, for messages (`DEPLACER`).
    pub fn statement(&self) -> &'static str {
        self.desc.kind.keyword()
    }
}

/// What a host's error type offers the VM beyond its message.
pub trait HostFailure: std::error::Error + Send + Sync + 'static {
    /// The line of the statement that started the motion that failed, when
    /// the motion ran while the program went on (the VM reports the error
    /// there rather than at the statement it had reached).
    fn started_at(&self) -> Option<u32> {
        None
    }
    /// A `help:` line, where the fix is obvious.
    fn help(&self) -> Option<String> {
        None
    }
}

/// An error of the host (the motion executive), carried through the VM in
/// [`ErrorKind::Host`] without the VM knowing its type. Consumers that know
/// the host's error type get it back with [`downcast_ref`](Self::downcast_ref).
#[derive(Clone, Debug)]
pub struct HostError(std::sync::Arc<dyn HostFailure>);

impl HostError {
    pub fn new(e: impl HostFailure) -> HostError {
        HostError(std::sync::Arc::new(e))
    }

    /// The host's own error, when it is a `T`.
    pub fn downcast_ref<T: HostFailure>(&self) -> Option<&T> {
        let e: &(dyn std::error::Error + 'static) = &*self.0;
        e.downcast_ref::<T>()
    }

    pub fn started_at(&self) -> Option<u32> {
        self.0.started_at()
    }

    pub fn help(&self) -> Option<String> {
        self.0.help()
    }
}

impl std::fmt::Display for HostError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// Two host errors are equal when they say the same (the VM compares
/// errors only in tests).
impl PartialEq for HostError {
    fn eq(&self, other: &HostError) -> bool {
        self.to_string() == other.to_string() && self.started_at() == other.started_at()
    }
}

/// A sensor's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SensorValue {
    Real(f64),
    Bool(bool),
    Trsf(Iso3),
}

/// A value read from or written to an ESVOIE channel (lm.md §6:
/// `ECRIRE/LIRE … SUR VOIE`, `SIGN_BOO` … `SIGN_TRSF`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChannelData {
    Bool(bool),
    Int(i64),
    Real(f64),
    Vec(Vec3),
    Trsf(Iso3),
}

/// The type a channel read asks for (the variable's, or the SIGN_
/// function's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelType {
    Bool,
    Int,
    Real,
    Vec,
    Trsf,
}

impl ChannelType {
    /// The LM type's keyword, for messages.
    pub fn keyword(self) -> &'static str {
        match self {
            ChannelType::Bool => "BOOLEEN",
            ChannelType::Int => "ENTIER",
            ChannelType::Real => "REEL",
            ChannelType::Vec => "VECTEUR",
            ChannelType::Trsf => "TRSF",
        }
    }
}

impl ChannelData {
    pub fn kind(&self) -> ChannelType {
        match self {
            ChannelData::Bool(_) => ChannelType::Bool,
            ChannelData::Int(_) => ChannelType::Int,
            ChannelData::Real(_) => ChannelType::Real,
            ChannelData::Vec(_) => ChannelType::Vec,
            ChannelData::Trsf(_) => ChannelType::Trsf,
        }
    }
}

/// A motion that the physical statement left running for the VM to watch:
/// its stop condition (`JUSQUA c`, evaluated by a monitor every `period`
/// while the robot moves, the robot stopped when c is true), its `QUAND`
/// guards (evaluated every `period` while it runs), or, once the VM has
/// asked for [`Host::leave_waits_to_vm`], the end of the motion that the
/// statement would have waited for (the VM waits, its monitors getting
/// their turns).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Watch {
    /// 1-based
    pub robot: u32,
    /// [s]: 1 / AVEC FREQUENCE, or the trajectory period
    pub period: f64,
    /// which of the robot's tasks the condition stops
    pub task: WatchedTask,
}

/// The task a [`Watch`]'s condition stops (thesis ch. 2 §3: a monitor per
/// motion and one per tool action).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WatchedTask {
    /// the robot's motion (DEPLACER … JUSQUA)
    #[default]
    Motion,
    /// its tool action (OUVRIR, FERMER, ECARTER, ACTIONNER … JUSQUA)
    Tool,
    /// the request to its running motion (ARRETER, DEPLACER IMMEDIAT,
    /// FIXER IMMEDIAT VITESSE) that its motion task has not taken yet: a
    /// statement with another request waits (through [`Host::busy`]) for
    /// the motion task's next activation instead of replacing it
    Request,
}

/// A unit of work an operator may step through (MODFON, lm.md §9): what
/// the background task is about to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorkKind {
    /// the first instruction of a new source line
    Line,
    /// a turn of a CYCLE about to start (`turn` from 1): the first when
    /// the background task enters the CYCLE (only in a run that
    /// [`Host::steps_lines`]), the others at the jump back; the position
    /// is the CYCLE's
    Cycle { turn: u64 },
    /// the start of a run whose program has no CYCLE (it is one cycle;
    /// only in a run that [`Host::steps_lines`])
    Start,
    /// a physical statement (a motion, a tool action, MANUEL, …)
    Action,
    /// segment `index` (from 2) of `of` of a VIA motion under way, handed
    /// by the host's motion task itself (the VM hands statements); the
    /// position is the DEPLACER's
    Segment { index: u32, of: u32 },
}

/// Where the background task is when it is about to do a unit of work.
#[derive(Clone, Copy, Debug)]
pub struct WorkAt<'a> {
    pub kind: WorkKind,
    /// the source file, as the executable names it
    pub file: &'a str,
    pub line: u32,
    pub col: u32,
    /// executive time [s]
    pub now: f64,
    /// the physical statement of an [`WorkKind::Action`]
    pub desc: Option<&'a MotionDesc>,
}

/// What runs physical statements for the VM.
pub trait Host {
    /// Runs the statement to its end; returns the executive time it took [s].
    fn physical(&mut self, request: &PhysicalRequest) -> Result<f64, ErrorKind>;
    /// Reads a sensor at `now` [s]; `None` when this host has no such sensor.
    fn sensor(
        &mut self,
        sensor: Sensor,
        args: [i64; 2],
        now: f64,
    ) -> Option<Result<SensorValue, ErrorKind>>;
    /// FORCE(i, v, r) at `now` [s]: robot `robot`'s (1-based) force along
    /// `v` expressed in the frame whose pose in STATION is `frame`; `None`
    /// when this host has no force sensing.
    fn force_along(
        &mut self,
        robot: i64,
        v: Vec3,
        frame: Iso3,
        now: f64,
    ) -> Option<Result<f64, ErrorKind>> {
        let _ = (robot, v, frame, now);
        None
    }
    /// `ECRIRE cmd DANS SIMUL` at `now` [s]: a command to the simulator
    /// (cell.md); a host without one refuses it.
    fn simul(&mut self, command: &str, now: f64) -> Result<(), ErrorKind> {
        let _ = (command, now);
        Err(ErrorKind::NotAvailable {
            what: "ECRIRE DANS SIMUL".into(),
        })
    }
    /// ROBOT(i) in STATION now (1-based), when the host drives robot `i`.
    fn robot_pose(&self, robot: u32) -> Option<Iso3>;
    /// When the next task above the background task wakes [s of executive
    /// time]; infinite when none will. The VM calls [`advance`](Self::advance)
    /// once its clock has passed it.
    fn next_event(&self) -> f64 {
        f64::INFINITY
    }
    /// The background task's clock has reached `now` [s]: runs every task of
    /// higher priority that is due by then (motion tasks wake at their
    /// trajectory periods).
    fn advance(&mut self, now: f64) -> Result<(), ErrorKind> {
        let _ = now;
        Ok(())
    }
    /// The watch the last physical statement asked for (its descriptor has
    /// `until` or `when`, or it left its wait to the VM), taken once.
    fn watch(&mut self) -> Option<Watch> {
        None
    }
    /// Asked once by the VM before it runs: from now on a physical statement
    /// that would hold the program until its robot is at rest returns at
    /// once with a [`Watch`] of that robot instead (the VM then waits with
    /// [`wait_until`](Self::wait_until), running its monitors meanwhile),
    /// and [`stop`](Self::stop) asks for the stop without waiting for the
    /// robot to be at rest. A host that ignores it waits itself, which is
    /// also correct but gives the monitors no turn during the wait.
    fn leave_waits_to_vm(&mut self) {}
    /// Once [`leave_waits_to_vm`](Self::leave_waits_to_vm) was asked: the
    /// running task (a robot's motion or its tool action) the last physical
    /// statement must wait for before it can start, taken once. The
    /// statement did nothing; the VM waits for that task (its monitors
    /// getting their turns) and hands the same statement again.
    fn busy(&mut self) -> Option<Watch> {
        None
    }
    /// The number of the motion robot `robot` (1-based) is running (its
    /// segment in the report), `None` at rest: a monitor of a motion ends
    /// when the robot no longer runs that motion.
    fn motion_of(&self, robot: u32) -> Option<u64> {
        self.moving(robot).then_some(0)
    }
    /// How often a statement-level `QUAND` is evaluated [s]: the trajectory
    /// period (lm.md §8 default 50 Hz).
    fn monitor_period(&self) -> f64 {
        0.02
    }
    /// The instructions a background task of `CODEBUT` runs before the
    /// next one gets its turn (`[executive] quantum`, lm.md §9).
    fn quantum(&self) -> u64 {
        100
    }
    /// Whether robot `robot` (1-based) is moving.
    fn moving(&self, robot: u32) -> bool {
        let _ = robot;
        false
    }
    /// Runs the other tasks until robot `robot` is at rest or the clock
    /// reaches `until` [s]; returns the time reached [s].
    fn wait_until(&mut self, robot: u32, until: f64) -> Result<f64, ErrorKind> {
        let _ = robot;
        Ok(until)
    }
    /// The stop condition of `line` came true at `now` [s]: brings robot
    /// `robot` to rest at full deceleration; returns the time that took [s]
    /// (0 once [`leave_waits_to_vm`](Self::leave_waits_to_vm) was asked:
    /// the stop is under way, the VM waits for the robot if it must).
    fn stop(&mut self, robot: u32, line: u32, now: f64) -> Result<f64, ErrorKind> {
        let _ = (robot, line, now);
        Ok(0.0)
    }
    /// Whether the task `watch` stops is still running (the robot moving,
    /// or its tool acting).
    fn watch_running(&self, watch: &Watch) -> bool {
        self.moving(watch.robot)
    }
    /// [`wait_until`](Self::wait_until) for the task `watch` stops.
    fn watch_wait_until(&mut self, watch: &Watch, until: f64) -> Result<f64, ErrorKind> {
        self.wait_until(watch.robot, until)
    }
    /// [`stop`](Self::stop) for the task `watch` stops.
    fn watch_stop(&mut self, watch: &Watch, line: u32, now: f64) -> Result<f64, ErrorKind> {
        self.stop(watch.robot, line, now)
    }
    /// The frames of one solid of the world model after a LIER or DELIER:
    /// the frame named `name` is now carried by robot `robot` (1-based),
    /// or by none (the host may attach a simulated object of that name).
    fn frame_carried(&mut self, name: &str, robot: Option<u32>) {
        let _ = (name, robot);
    }
    /// A warning of the run at `file`:`line` (e.g. a monitor that cannot
    /// keep its frequency).
    fn warning(&mut self, file: &str, line: u32, message: String) {
        let _ = (file, line, message);
    }
    /// The watchdog (thesis ch. 2 §3.5): the monitor of `file`:`line`
    /// cannot keep its period; a warning of the run that `lm validate`
    /// counts as a failure of its own kind.
    fn watchdog(&mut self, file: &str, line: u32, message: String) {
        self.warning(file, line, message);
    }
    /// The program ended at `now` [s]: runs the other tasks until nothing
    /// moves; returns the executive time that took [s].
    fn finish(&mut self, now: f64) -> Result<f64, ErrorKind> {
        let _ = now;
        Ok(0.0)
    }
    /// `LIRE v SUR VOIE channel`, `SIGN_…(channel)` at `now` [s]: a value of
    /// type `want` from the channel (the ESVOIE devices of the cell).
    fn channel_read(
        &mut self,
        channel: i64,
        want: ChannelType,
        now: f64,
    ) -> Result<ChannelData, ErrorKind> {
        let _ = (channel, want, now);
        Err(ErrorKind::NotAvailable {
            what: "ESVOIE channels (SUR VOIE) without a cell".into(),
        })
    }
    /// `ECRIRE value SUR VOIE channel` at `now` [s].
    fn channel_write(
        &mut self,
        channel: i64,
        value: ChannelData,
        now: f64,
    ) -> Result<(), ErrorKind> {
        let _ = (channel, value, now);
        Err(ErrorKind::NotAvailable {
            what: "ESVOIE channels (SUR VOIE) without a cell".into(),
        })
    }
    /// A stop asked from outside the run (the operator; `lm run`'s
    /// signals through a [`super::StopFlag`]): its code, or `None`. The VM
    /// polls it at its time checkpoints and ends the run with
    /// [`ErrorKind::Stopped`].
    fn stop_requested(&self) -> Option<usize> {
        None
    }
    /// Asked once before the run: whether the host wants
    /// [`before_work`](Self::before_work) at every new source line (an
    /// operator is stepping the run; the VM then runs a dispatch loop that
    /// looks for them, which a plain run does not pay for).
    fn steps_lines(&self) -> bool {
        false
    }
    /// The background task is about to do `at` (a new line, only when
    /// [`steps_lines`](Self::steps_lines); a CYCLE's turn; a
    /// physical statement): the host may hold it (an operator's key, in
    /// wall-clock time only) or end the run with an error
    /// ([`ErrorKind::Stopped`] for the operator's stop).
    fn before_work(&mut self, at: &WorkAt) -> Result<(), ErrorKind> {
        let _ = at;
        Ok(())
    }
}

/// No physical world: every physical statement is refused (it needs a
/// cell and the motion executive, which `vm::run` does not have).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHost;

impl Host for NoHost {
    fn physical(&mut self, request: &PhysicalRequest) -> Result<f64, ErrorKind> {
        Err(ErrorKind::NoHost {
            what: request.desc.to_string(),
        })
    }

    fn sensor(&mut self, _: Sensor, _: [i64; 2], _: f64) -> Option<Result<SensorValue, ErrorKind>> {
        None
    }

    fn robot_pose(&self, _: u32) -> Option<Iso3> {
        None
    }
}
