//! A saved model state read back in the order the model wrote it (`Model::save_state`):
//! each part takes its values with [`StateReader`], and the reader, not a count kept by
//! hand, says whether the saved state had as many values as the model reads.

/// The values of a saved model state, taken in order.
pub struct StateReader<'a> {
    data: &'a [f64],
    read: usize,
    /// the instance's time the state was saved at, where known
    time: Option<f64>,
}

impl<'a> StateReader<'a> {
    pub fn new(data: &'a [f64]) -> StateReader<'a> {
        StateReader {
            data,
            read: 0,
            time: None,
        }
    }

    /// The same, for a state saved at the instance's time `time`: a sampled block's next
    /// sample is then checked against it ([`StateReader::next_sample`]).
    pub fn at(self, time: f64) -> StateReader<'a> {
        StateReader {
            time: Some(time),
            ..self
        }
    }

    /// Checks a sampled block's next sample time against the saved time: a block that has
    /// taken every sample before its time has its next one within a period after it. One
    /// elsewhere contradicts the time (a sample far behind would be caught up one period
    /// at a time, without end; found by fuzz/, state target).
    pub fn next_sample(&self, what: &str, next: f64, period: f64) -> Result<(), String> {
        let Some(now) = self.time else {
            return Ok(());
        };
        let tol = 1e-6 * period + 1e-12 * now.abs();
        if next.is_finite() && next >= now - tol && next <= now + period + tol {
            Ok(())
        } else {
            Err(format!(
                "{what}: the saved next sample at {next} s does not follow the saved time {now} s (a sample every {period} s)"
            ))
        }
    }

    /// The next value, as a count of samples: a whole number from 0 to 2^53.
    pub fn count(&mut self, what: &str) -> Result<u64, String> {
        let k = self.value()?;
        if k >= 0.0 && k.fract() == 0.0 && k <= 9_007_199_254_740_992.0 {
            Ok(k as u64)
        } else {
            Err(format!(
                "{what}: the saved count {k} is not a whole number of samples"
            ))
        }
    }

    /// The next `n` values.
    pub fn slice(&mut self, n: usize) -> Result<&'a [f64], String> {
        let end = self.read + n;
        if end > self.data.len() {
            return Err(format!(
                "the saved model state ends after {} values; the model reads more",
                self.data.len()
            ));
        }
        let s = &self.data[self.read..end];
        self.read = end;
        Ok(s)
    }

    /// The next `N` values.
    pub fn array<const N: usize>(&mut self) -> Result<[f64; N], String> {
        Ok(self.slice(N)?.try_into().expect("N values"))
    }

    /// The next `N` values, which must be finite (`what` names them in the refusal): for
    /// the states a healthy model never leaves NaN or infinite.
    pub fn finite<const N: usize>(&mut self, what: &str) -> Result<[f64; N], String> {
        let at = self.read;
        let values: [f64; N] = self.array()?;
        match values.iter().position(|x| !x.is_finite()) {
            Some(k) => Err(format!(
                "the saved model state's value {} ({what}) is {}; it must be finite",
                at + k,
                values[k]
            )),
            None => Ok(values),
        }
    }

    /// The next value.
    pub fn value(&mut self) -> Result<f64, String> {
        Ok(self.slice(1)?[0])
    }

    /// The next value, as a flag (saved as 0 or 1).
    pub fn flag(&mut self) -> Result<bool, String> {
        Ok(self.value()? != 0.0)
    }

    /// Checks that the model read every saved value.
    pub fn finish(self) -> Result<(), String> {
        if self.read == self.data.len() {
            Ok(())
        } else {
            Err(format!(
                "the saved model state has {} values; the model reads {}",
                self.data.len(),
                self.read
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_in_order_and_the_count_is_checked() {
        let data = [1.0, 2.0, 3.0, 0.0, 5.0];
        let mut r = StateReader::new(&data);
        assert_eq!(r.value(), Ok(1.0));
        assert_eq!(r.array::<2>(), Ok([2.0, 3.0]));
        assert_eq!(r.flag(), Ok(false));
        assert_eq!(
            StateReader::new(&data).finish(),
            Err("the saved model state has 5 values; the model reads 0".into())
        );
        assert_eq!(
            r.slice(2),
            Err("the saved model state ends after 5 values; the model reads more".into())
        );
        assert_eq!(r.value(), Ok(5.0));
        assert_eq!(r.finish(), Ok(()));
    }
}
