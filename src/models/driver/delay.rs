//! A delay of whole samples: a ring of the last values (the driver's visual reaction delay,
//! the arm's reflex delay). No allocation: the ring is `N` values long, so at most `N − 1`
//! samples of delay.

use crate::models::contract::StateReader;

#[derive(Clone, Debug)]
pub struct Delay<const N: usize> {
    ring: [f64; N],
    head: usize,
    n: usize,
}

impl<const N: usize> Delay<N> {
    /// `delay` seconds (the parameter `name`) of samples `ts` apart (the parameter `step`),
    /// rounded to whole samples, starting from zeros.
    pub fn new(name: &str, delay: f64, step: &str, ts: f64) -> Result<Self, String> {
        let n = (delay / ts).round();
        if n > (N - 1) as f64 {
            return Err(format!(
                "{name} = {delay} s is {n} samples of {step} = {ts} s; at most {} are allowed",
                N - 1
            ));
        }
        Ok(Delay {
            ring: [0.0; N],
            head: 0,
            n: n as usize,
        })
    }

    /// As if `x` had been pushed for as long as the delay.
    pub fn fill(&mut self, x: f64) {
        self.ring = [x; N];
    }

    /// This sample's value in; the value of `n` samples ago out.
    pub fn push(&mut self, x: f64) -> f64 {
        self.ring[self.head] = x;
        let out = self.ring[(self.head + N - self.n) % N];
        self.head = (self.head + 1) % N;
        out
    }


    pub fn save(&self, out: &mut Vec<f64>) {
        out.push(self.head as f64);
        out.extend_from_slice(&self.ring);
    }

    pub fn restore(&mut self, saved: &mut StateReader<'_>) -> Result<(), String> {
        self.head = (saved.value()? as usize) % N;
        self.ring.copy_from_slice(saved.slice(N)?);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_out_after_whole_samples() {
        let mut d = Delay::<8>::new("d", 0.031, "step", 0.01).unwrap();
        let out: Vec<f64> = (1..=6).map(|k| d.push(k as f64)).collect();
        assert_eq!(out, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        d.fill(9.0);
        assert_eq!(d.push(1.0), 9.0);
        let none = Delay::<8>::new("d", 0.0, "step", 0.01).unwrap();
        let mut none = none;
        assert_eq!(none.push(5.0), 5.0);
        let e = Delay::<8>::new("reflexDelay", 0.08, "armStep", 0.01).unwrap_err();
        assert_eq!(
            e,
            "reflexDelay = 0.08 s is 8 samples of armStep = 0.01 s; at most 7 are allowed"
        );
    }
}
