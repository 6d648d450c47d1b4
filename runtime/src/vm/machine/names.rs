//! Names for messages: a variable, frame or array element as the program
//! wrote it, from the unit's local names and the program's globals.

use super::*;

impl Machine<'_> {
    pub(super) fn global_name(&self, ar: usize, slot: u32) -> String {
        self.prog
            .globals
            .iter()
            .find(|g| g.dims.is_empty() && area::of(g.ty) == ar && g.slot == slot)
            .map(|g| g.name.clone())
            .unwrap_or_else(|| "a variable".into())
    }

    pub(super) fn local_name(&self, unit: u32, ar: usize, n: u32) -> String {
        self.prog.units[unit as usize]
            .local_name(ar, n)
            .map(str::to_string)
            .unwrap_or_else(|| "a variable".into())
    }

    pub(super) fn frame_name(&self, unit: u32, bases: &[u32; area::COUNT], f: u32) -> String {
        if f == STATION {
            return "STATION".into();
        }
        if f < self.g0 {
            return format!("ROBOT({f})");
        }
        let gslot = f - self.g0;
        if let Some(g) = self
            .prog
            .globals
            .iter()
            .find(|g| g.ty == Type::Frame && g.dims.is_empty() && g.slot == gslot)
        {
            return g.name.clone();
        }
        if f >= bases[area::FRAME] {
            return self.local_name(unit, area::FRAME, f - bases[area::FRAME]);
        }
        "a REPERE".into()
    }

    pub(super) fn world_err(
        &self,
        unit: u32,
        bases: &[u32; area::COUNT],
        frame: u32,
        e: WorldError,
    ) -> ErrorKind {
        let who = |r: u32| {
            if r == 0 {
                "STATION".to_string()
            } else {
                format!("ROBOT({r})")
            }
        };
        match e {
            WorldError::Unassigned(f) => ErrorKind::Unassigned {
                name: self.frame_name(unit, bases, f),
            },
            WorldError::StateSolid(0) => ErrorKind::MoveStation {
                frame: self.frame_name(unit, bases, frame),
            },
            WorldError::StateSolid(r) => ErrorKind::MoveStateSolid {
                frame: self.frame_name(unit, bases, frame),
                robot: r,
            },
            WorldError::TwoStateFrames(a, b) => ErrorKind::TwoStateFrames {
                a: who(a),
                b: who(b),
            },
        }
    }

    pub(super) fn elem_name(&self) -> String {
        match &self.last_elem {
            Some((name, idx, nd)) => {
                let parts: Vec<String> =
                    idx[..*nd as usize].iter().map(|i| i.to_string()).collect();
                format!("{name}({})", parts.join(","))
            }
            None => "an array element".into(),
        }
    }

    pub(super) fn src_name(&self, s: Src, unit: u32) -> ErrorKind {
        ErrorKind::Unassigned {
            name: match s {
                Src::G(g) => self.global_name(area::INT, g),
                Src::L(n) => self.local_name(unit, area::INT, n),
                Src::K(_) => "a constant".into(),
            },
        }
    }
}
