//! LIRE: a value of each type read from the terminal or an input file.

use super::*;

impl Machine<'_> {
    pub(super) fn read_value(&mut self, ty: Type) -> Result<Read, ErrorKind> {
        let policy = &self.policy;
        let (scan, name, mut more): (
            &mut Scanner,
            String,
            Box<dyn FnMut() -> Option<String> + '_>,
        ) = match self.in_file {
            Some(f) => {
                let slot = self
                    .files
                    .get_mut(f as usize)
                    .ok_or_else(|| corrupt("file slot"))?;
                let name = slot.decl.path.clone();
                (slot.reader(policy)?, name, Box::new(|| None))
            }
            None => {
                let stdin = &mut *self.stdin;
                (
                    &mut self.stdin_scan,
                    "standard input".to_string(),
                    Box::new(move || {
                        let mut l = String::new();
                        match stdin.read_line(&mut l) {
                            Ok(0) | Err(_) => None,
                            Ok(_) => Some(l),
                        }
                    }),
                )
            }
        };
        let r = match ty {
            Type::Int => scan.read_int(&mut more).map(Read::I),
            Type::Real => scan.read_real(&mut more).map(Read::R),
            Type::Bool => scan.read_bool(&mut more).map(Read::B),
            Type::Vec => scan
                .read_vect(&mut more)
                .map(|v| Read::V(Vec3::new(v[0], v[1], v[2]))),
            _ => scan
                .read_trsf(&mut more)
                .map(|p| Read::T(math::trsf(p[0], p[1], p[2], p[3], p[4], p[5]))),
        };
        r.map_err(|e| input_err(&name, e))
    }
}
