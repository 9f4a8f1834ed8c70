//! How many pairs the CPU pair loops compute at once: the instruction set they run on.
//!
//! The vectorised loops sum a particle's pairs lane by lane, then across the lanes, so a
//! result depends on the lane width (not on the thread count): the summary and the
//! checkpoint record it, and `--simd` forces one for a run that must reproduce another.

use std::fmt;
use std::str::FromStr;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Lanes {
    /// One pair at a time: the reference loop, the same on every machine.
    Scalar,
    /// 8 lanes of f32 (x86-64 with AVX2 and FMA, pulp's `V3`).
    Avx2,
    /// 16 lanes of f32 (x86-64 with AVX-512 F/BW/CD/DQ/VL, pulp's `V4`).
    Avx512,
}

impl Lanes {
    pub const ALL: [Lanes; 3] = [Lanes::Scalar, Lanes::Avx2, Lanes::Avx512];

    pub fn width(self) -> usize {
        match self {
            Lanes::Scalar => 1,
            Lanes::Avx2 => 8,
            Lanes::Avx512 => 16,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Lanes::Scalar => "scalar",
            Lanes::Avx2 => "avx2",
            Lanes::Avx512 => "avx512",
        }
    }

    /// Whether this CPU runs them, by the same test the loops' dispatch makes.
    pub fn available(self) -> bool {
        match self {
            Lanes::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Lanes::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Lanes::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest this CPU runs: what a run uses unless told otherwise.
    pub fn best() -> Lanes {
        Lanes::ALL
            .into_iter()
            .rev()
            .find(|l| l.available())
            .unwrap_or(Lanes::Scalar)
    }

    /// Those this CPU runs, narrowest first.
    pub fn on_this_cpu() -> Vec<Lanes> {
        Lanes::ALL.into_iter().filter(|l| l.available()).collect()
    }

    /// `self` if this CPU runs it, else an error that says what it has.
    pub fn checked(self) -> Result<Lanes, String> {
        if self.available() {
            return Ok(self);
        }
        let have: Vec<_> = Lanes::on_this_cpu().iter().map(|l| l.name()).collect();
        Err(format!(
            "this CPU cannot run {} lanes (it has: {})",
            self.name(),
            have.join(", ")
        ))
    }
}

impl fmt::Display for Lanes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Lanes {
    type Err = String;

    fn from_str(s: &str) -> Result<Lanes, String> {
        Lanes::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| format!("`{s}`: expected one of scalar, avx2, avx512"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_the_best_is_available() {
        for l in Lanes::ALL {
            assert_eq!(l.name().parse::<Lanes>(), Ok(l));
        }
        assert!("sse".parse::<Lanes>().is_err());
        assert!(Lanes::best().available());
        assert!(Lanes::Scalar.available());
        assert_eq!(Lanes::on_this_cpu().last(), Some(&Lanes::best()));
    }
}
