//! The printed forms of LM values (lm.md §5): what ECRIRE writes, chosen so
//! that LIRE and the compiler can read it back.

use crate::math::{trsf_params, Iso3, Vec3};

/// A REEL as ECRIRE writes it ([`crate::math::print_real`], which `lm dis`
/// shares).
pub use crate::math::print_real as real;

pub fn vect(v: &Vec3) -> String {
    format!("VECT({},{},{})", real(v.x), real(v.y), real(v.z))
}

/// A TRSF or REPERE: `TRSF(x,y,z,psi,theta,phi)` with the canonical ZYX
/// angles of [`trsf_params`].
pub fn trsf(t: &Iso3) -> String {
    let p = trsf_params(t);
    let parts: Vec<String> = p.iter().map(|&x| real(x)).collect();
    format!("TRSF({})", parts.join(","))
}

pub fn boolean(b: bool, english: bool) -> &'static str {
    match (b, english) {
        (true, false) => "VRAI",
        (false, false) => "FAUX",
        (true, true) => "TRUE",
        (false, true) => "FALSE",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{trsf as mk, PI};

    #[test]
    fn reals_print_as_the_spec_says() {
        assert_eq!(real(100.0), "100.");
        assert_eq!(real(0.5), "0.5");
        assert_eq!(real(PI), "3.141593");
        assert_eq!(real(-0.0), "0.");
        assert_eq!(real(-1e-9), "0.");
        assert_eq!(real(-2.5), "-2.5");
        assert_eq!(real(1e-6), "0.000001");
    }

    #[test]
    fn minus_pi_prints_as_pi() {
        let t = mk(1.0, 2.0, 3.0, -PI, 0.0, 0.0);
        assert_eq!(trsf(&t), "TRSF(1.,2.,3.,3.141593,0.,0.)");
    }
}
